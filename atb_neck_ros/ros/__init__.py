"""The ROS 2 shell: node, bag player, recorder, replay (the launch equivalent). No physics here."""
