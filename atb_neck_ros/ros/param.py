"""A thin parameter client: list, get and set a running node's parameters (what ``ros2 param``
does, for installs without ros2cli).

Uses the node's ListParameters / GetParameters / SetParameters services through
``rclpy.parameter_client.AsyncParameterClient``. A value given as text is typed the way
``ros2 param set`` types it (``rclpy.parameter.get_parameter_value``: YAML, so ``true`` is a
bool, ``300`` an integer, ``0.05`` a float, anything else a string). Every failure — the node
not found, an unknown parameter, a value the node refuses (with the node's reason) — is one
:class:`~atb_neck_ros.errors.UserError`.
"""

from __future__ import annotations

import rclpy
from rcl_interfaces.msg import Parameter, ParameterType
from rclpy.parameter import get_parameter_value, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient

from ..errors import UserError

SERVICE_TIMEOUT = 10.0      # s to discover the node's parameter services (DDS discovery)
CALL_TIMEOUT = 10.0         # s for one service call


class ParamClient:
    """Parameter services of node ``target`` (e.g. ``atb_neck`` or ``/atb_neck``)."""

    def __init__(self, target: str, timeout: float = SERVICE_TIMEOUT):
        self.target = target if target.startswith("/") else "/" + target
        self.node = rclpy.create_node("atb_neck_param_client")
        self.client = AsyncParameterClient(self.node, self.target)
        if not self.client.wait_for_services(timeout_sec=timeout):
            self.close()
            raise UserError(f"node {self.target}: no parameter services after {timeout:.0f} s "
                            f"(is it running, on this ROS_DOMAIN_ID?)")

    def close(self):
        self.node.destroy_node()

    def _call(self, future):
        rclpy.spin_until_future_complete(self.node, future, timeout_sec=CALL_TIMEOUT)
        if not future.done() or future.result() is None:
            raise UserError(f"node {self.target}: no answer within {CALL_TIMEOUT:.0f} s")
        return future.result()

    def list(self, prefix: str | None = None) -> list:
        res = self._call(self.client.list_parameters([prefix] if prefix else None))
        return sorted(res.result.names)

    def get(self, names) -> dict:
        """name -> Python value; UserError naming a parameter the node does not have."""
        names = list(names)
        res = self._call(self.client.get_parameters(names))
        out = {}
        for name, v in zip(names, res.values):
            if v.type == ParameterType.PARAMETER_NOT_SET:
                raise UserError(f"node {self.target}: no parameter {name}")
            out[name] = parameter_value_to_python(v)
        return out

    def set(self, name: str, text: str):
        """Set ``name`` from its text form; returns the typed value, UserError with the node's
        reason when refused."""
        value = get_parameter_value(text)
        res = self._call(self.client.set_parameters([Parameter(name=name, value=value)]))
        r = res.results[0]
        if not r.successful:
            raise UserError(f"node {self.target} refused {name} = {text}: "
                            f"{r.reason or 'no reason given'}")
        return parameter_value_to_python(value)
