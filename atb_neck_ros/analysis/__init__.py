"""Analysis: running a config on a bag, summaries, metrics, failure windows, diagnosis, fits,
reports. No rclpy here."""
