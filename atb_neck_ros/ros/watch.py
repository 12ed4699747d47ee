"""Listen to ``/diagnostics`` and hand each status of one node to a callback (no physics).

``head_neck_node`` publishes one DiagnosticStatus named ``"<node>: head/neck model"`` at 5 Hz;
its key/values are what ``atb-neck watch`` shows (the same as ``ros2 topic echo /diagnostics``).
"""

from __future__ import annotations

import rclpy
from diagnostic_msgs.msg import DiagnosticArray


def watch(node_name: str, on_status, stop=lambda: False) -> None:
    """Spin until ``stop()`` or Ctrl-C; ``on_status(level, message, values)`` per status of
    ``node_name`` (values: key -> text)."""
    node = rclpy.create_node("atb_neck_watch")
    want = node_name.lstrip("/")

    def cb(msg):
        for st in msg.status:
            if st.name.split(":", 1)[0] == want:
                on_status(int.from_bytes(st.level, "little") if isinstance(st.level, bytes)
                          else int(st.level), st.message, {kv.key: kv.value for kv in st.values})

    node.create_subscription(DiagnosticArray, "/diagnostics", cb, 10)
    try:
        while not stop():
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
