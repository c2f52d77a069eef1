"""Parameter fuzzing of a running node over its standard parameter services (no tests here).

:func:`fuzz_node` lists the node's parameters, and for every writable one sends
wrong types, an attempt to unset it, negative, zero, huge and non-finite values
and (arrays) wrong lengths through ``set_parameters``, one request per value.  For
each value it checks with ``get_parameters``:

* rejected: the result carries a non-empty reason and the old value is still in
  force;
* accepted: the new value is stored; it is then set back to the old value (which
  must succeed) so every case starts from the node's configured state.

Wrong types, unsetting and non-finite values must always be rejected; which of
the other values a node accepts is the caller's table (``accepted``: parameter ->
case labels), every other case must be rejected.  Read-only parameters are tried
once (their own value again) and must be refused as read-only.  The node must
still answer afterwards.  :func:`fuzz_node` returns the outcomes
{(parameter, label): (accepted, reason)} for further assertions.
"""

from __future__ import annotations

import math
import time

from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rclpy.parameter import Parameter

HUGE = 1e300
BIG_INT = 2**62
ALWAYS_REJECTED = ("wrong type", "unset", "nan", "inf", "-inf")


def _kind(label):
    return label.split(":")[0]


def cases_for(ptype: int, current):
    """(label, Parameter.Type, value) cases for a parameter of type ``ptype``."""
    T = Parameter.Type
    nonfinite = [("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf)]
    unset = [("unset", T.NOT_SET, None)]
    if ptype == ParameterType.PARAMETER_DOUBLE:
        return [
            ("wrong type: string", T.STRING, "1.0"),
            ("wrong type: bool", T.BOOL, True),
            ("wrong type: integer", T.INTEGER, 1),
            ("wrong type: double array", T.DOUBLE_ARRAY, [1.0, 2.0]),
            *unset,
            ("negative", T.DOUBLE, -1.0),
            ("zero", T.DOUBLE, 0.0),
            ("huge", T.DOUBLE, HUGE),
            ("-huge", T.DOUBLE, -HUGE),
            *[(label, T.DOUBLE, v) for label, v in nonfinite],
        ]
    if ptype == ParameterType.PARAMETER_INTEGER:
        return [
            ("wrong type: string", T.STRING, "1"),
            ("wrong type: double", T.DOUBLE, 1.5),
            ("wrong type: bool", T.BOOL, True),
            *unset,
            ("negative", T.INTEGER, -1),
            ("zero", T.INTEGER, 0),
            ("huge", T.INTEGER, BIG_INT),
        ]
    if ptype == ParameterType.PARAMETER_BOOL:
        return [
            ("wrong type: string", T.STRING, "true"),
            ("wrong type: integer", T.INTEGER, 1),
            ("wrong type: double", T.DOUBLE, 1.0),
            *unset,
            ("flipped", T.BOOL, not current),
        ]
    if ptype == ParameterType.PARAMETER_STRING:
        return [
            ("wrong type: double", T.DOUBLE, 1.0),
            ("wrong type: bool", T.BOOL, True),
            ("wrong type: string array", T.STRING_ARRAY, [str(current)]),
            *unset,
            ("empty", T.STRING, ""),
            ("nonsense", T.STRING, "no_such_value_\u00e9"),
            ("huge", T.STRING, "x" * 100_000),
        ]
    if ptype == ParameterType.PARAMETER_DOUBLE_ARRAY:
        n = len(current)
        base = list(current) if n else [1.0]
        cases = [
            ("wrong type: double", T.DOUBLE, 1.0),
            ("wrong type: string array", T.STRING_ARRAY, ["1.0"] * max(n, 1)),
            ("wrong type: integer array", T.INTEGER_ARRAY, [1] * max(n, 1)),
            *unset,
            ("length: empty", T.DOUBLE_ARRAY, []),
            ("length: one more", T.DOUBLE_ARRAY, base + [base[-1]]),
            ("length: huge", T.DOUBLE_ARRAY, [1.0] * 100_000),
        ]
        if n > 1:
            cases.append(("length: one less", T.DOUBLE_ARRAY, base[:-1]))
        for label, v in [("negative", -1.0), ("zero", 0.0), ("huge", HUGE), *nonfinite]:
            cases.append((label, T.DOUBLE_ARRAY, [v] + base[1:]))  # the first element replaced
        return cases
    if ptype == ParameterType.PARAMETER_STRING_ARRAY:
        base = list(current) or ["a"]
        return [
            ("wrong type: string", T.STRING, base[0]),
            ("wrong type: double array", T.DOUBLE_ARRAY, [1.0] * len(base)),
            *unset,
            ("length: empty", T.STRING_ARRAY, []),
            ("length: one more", T.STRING_ARRAY, base + [base[-1]]),
            ("nonsense", T.STRING_ARRAY, ["no_such_value"] + base[1:]),
        ]
    return [("wrong type: string", T.STRING, "x"), *unset]


class ParameterClient:
    """Persistent clients for one node's parameter services, on a RosPeer."""

    def __init__(self, peer, node_name, timeout=10.0):
        self.peer = peer
        self.timeout = timeout
        node = peer.node
        self.clients = {
            srv: node.create_client(srv, f"/{node_name}/{name}")
            for srv, name in (
                (SetParameters, "set_parameters"),
                (GetParameters, "get_parameters"),
                (ListParameters, "list_parameters"),
                (DescribeParameters, "describe_parameters"),
            )
        }
        for client in self.clients.values():
            assert client.wait_for_service(timeout_sec=30.0), f"/{node_name} parameter services missing"

    def _call(self, srv, request):
        future = self.clients[srv].call_async(request)
        deadline = time.monotonic() + self.timeout
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.002)
        assert future.done(), f"{srv.__name__} did not answer (node dead or hung?)"
        return future.result()

    def names(self):
        return list(self._call(ListParameters, ListParameters.Request(depth=0)).result.names)

    def describe(self, names):
        return list(self._call(DescribeParameters, DescribeParameters.Request(names=names)).descriptors)

    def get_msgs(self, names):
        return list(self._call(GetParameters, GetParameters.Request(names=names)).values)

    def get(self, name):
        value = Parameter.from_parameter_msg(ParameterMsg(name=name, value=self.get_msgs([name])[0])).value
        return list(value) if hasattr(value, "typecode") or isinstance(value, tuple) else value

    def set(self, name, ptype, value):
        if ptype == Parameter.Type.NOT_SET:
            msg = ParameterMsg(name=name)  # type NOT_SET: a request to undeclare it
        else:
            msg = Parameter(name, ptype, value).to_parameter_msg()
        return self._call(SetParameters, SetParameters.Request(parameters=[msg])).results[0]


def _same(a, b):
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def fuzz_node(peer, node_name, accepted=None, skip=("use_sim_time",)):
    """Fuzz every parameter of ``node_name``; see the module docstring. Returns the outcomes."""
    accepted = {k: set(v) for k, v in (accepted or {}).items()}
    client = ParameterClient(peer, node_name)
    names = [n for n in client.names() if n not in skip and not n.startswith("qos_overrides.")]
    descriptors = dict(zip(names, client.describe(names)))
    outcomes = {}
    failures = []
    for name in names:
        desc = descriptors[name]
        old = client.get(name)
        if desc.read_only:
            result = client.set(name, Parameter.Type(desc.type), old)
            outcomes[(name, "read-only")] = (result.successful, result.reason)
            if result.successful or "read-only" not in result.reason:
                failures.append(f"{name} (read-only) set to its own value: {result.successful} {result.reason!r}")
            continue
        for label, ptype, value in cases_for(desc.type, old):
            result = client.set(name, ptype, value)
            outcomes[(name, label)] = (result.successful, result.reason)
            now = client.get(name)
            must_reject = _kind(label) in ALWAYS_REJECTED or label in ALWAYS_REJECTED
            if result.successful:
                if must_reject or label not in accepted.get(name, set()):
                    failures.append(f"{name} = {label}: accepted, expected a rejection")
                if not _same(now, value):
                    failures.append(f"{name} = {label}: accepted but get_parameters gives {now!r}")
                back = client.set(name, Parameter.Type(desc.type), old)
                if not back.successful:
                    failures.append(f"{name}: could not restore {old!r}: {back.reason}")
            else:
                if label in accepted.get(name, set()):
                    failures.append(f"{name} = {label}: rejected ({result.reason!r}), expected accepted")
                if not result.reason.strip():
                    failures.append(f"{name} = {label}: rejected without a reason")
                if not _same(now, old):
                    failures.append(f"{name} = {label}: rejected but the value changed to {now!r}")
        unknown = set(accepted.get(name, set())) - {label for label, _, _ in cases_for(desc.type, old)}
        if unknown:
            failures.append(f"{name}: unknown labels in the accepted table {sorted(unknown)}")
    assert not failures, "\n".join(failures)
    assert client.names(), "the node stopped answering"
    return outcomes
