"""A gRPC client nobody here wrote: Python grpcio with reflection and health.

Run against a running `reachguard serve` (`.ci/run` does, after
`pip install -r tests/python/requirements.txt`):

    python3 tests/python/grpc_client.py 127.0.0.1:50051

It knows no .proto file and no generated code. It asks the server's
reflection service (grpcio-reflection speaks v1alpha) for the descriptors,
builds the message classes from them, parses the README's gRPC example
(`config/requests/example.grpc.json`, proto3 JSON mapping) with protobuf's own
JSON parser, and checks:

* the health service reports SERVING for the whole server and the Verifier;
* reflection (v1alpha) lists the Verifier, health and itself;
* the example is the REST example (`example.json`) in that mapping;
* Verify answers the example with two verdicts, `follow` unsafe by collision
  and `stop` safe, `selected = 1`;
* a request without `human` is INVALID_ARGUMENT naming the field, also as a
  `google.rpc.BadRequest` field violation in the status details;
* GetRobot describes six joints.

Exit status 0 on success; any failed check raises.
"""

import json
import pathlib
import sys

import grpc
from google.protobuf import descriptor_pool, json_format, message_factory
from google.rpc import error_details_pb2
from grpc_health.v1 import health_pb2, health_pb2_grpc
from grpc_status import rpc_status
from grpc_reflection.v1alpha.proto_reflection_descriptor_database import (
    ProtoReflectionDescriptorDatabase,
)

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "config" / "requests" / "example.grpc.json"
REST_EXAMPLE = ROOT / "config" / "requests" / "example.json"


def same_as_rest_example(grpc_json: dict) -> None:
    """The gRPC example is the REST example in the proto3 JSON mapping."""
    rest = json.loads(REST_EXAMPLE.read_text())

    def to_rest(t):
        return {"pieces": [{"duration": p["duration"], "coeffs": [c["c"] for c in p["coeffs"]]}
                           for p in t["pieces"]]}

    mapped = dict(grpc_json)
    mapped["committed"] = to_rest(grpc_json["committed"])
    mapped["candidates"] = [
        {**c, "trajectory": to_rest(c["trajectory"])} if "trajectory" in c else c
        for c in grpc_json["candidates"]
    ]
    assert mapped == rest, (mapped, rest)


def main(addr: str) -> None:
    channel = grpc.insecure_channel(addr)
    grpc.channel_ready_future(channel).result(timeout=30)

    health = health_pb2_grpc.HealthStub(channel)
    for service in ("", "reachguard.v1.Verifier"):
        status = health.Check(health_pb2.HealthCheckRequest(service=service), timeout=10).status
        assert status == health_pb2.HealthCheckResponse.SERVING, (service, status)

    db = ProtoReflectionDescriptorDatabase(channel)
    services = set(db.get_services())
    for want in (
        "reachguard.v1.Verifier",
        "grpc.health.v1.Health",
        "grpc.reflection.v1alpha.ServerReflection",
    ):
        assert want in services, (want, services)
    pool = descriptor_pool.DescriptorPool(db)
    verifier = pool.FindServiceByName("reachguard.v1.Verifier")
    methods = [m.name for m in verifier.methods]
    assert methods == ["Verify", "VerifyStream", "GetRobot"], methods

    def message(name):
        return message_factory.GetMessageClass(pool.FindMessageTypeByName(name))

    VerifyRequest = message("reachguard.v1.VerifyRequest")
    VerifyResponse = message("reachguard.v1.VerifyResponse")
    GetRobotRequest = message("reachguard.v1.GetRobotRequest")
    RobotInfo = message("reachguard.v1.RobotInfo")

    verify = channel.unary_unary(
        "/reachguard.v1.Verifier/Verify",
        request_serializer=lambda m: m.SerializeToString(),
        response_deserializer=VerifyResponse.FromString,
    )
    same_as_rest_example(json.loads(EXAMPLE.read_text()))
    request = json_format.Parse(EXAMPLE.read_text(), VerifyRequest())
    reply = verify(request, timeout=10)
    verdicts = [(v.name, v.safe, v.reason) for v in reply.verdicts]
    reason = pool.FindEnumTypeByName("reachguard.v1.Reason")
    names = [(n, s, reason.values_by_number[r].name) for n, s, r in verdicts]
    assert len(verdicts) == 2, names
    assert verdicts[0][0] == "follow" and not verdicts[0][1], names
    assert verdicts[1][0] == "stop" and verdicts[1][1], names
    assert reply.HasField("selected") and reply.selected == 1, reply
    print("Verify:", names, "selected", reply.selected)

    # fail-safe contract: a request without `human` is refused, naming it
    request.ClearField("human")
    try:
        verify(request, timeout=10)
    except grpc.RpcError as e:
        assert e.code() == grpc.StatusCode.INVALID_ARGUMENT, e
        assert "human" in e.details(), e.details()
        # the richer error model: a google.rpc.BadRequest naming the field
        status = rpc_status.from_call(e)
        assert status is not None, "no grpc-status-details-bin"
        bad = error_details_pb2.BadRequest()
        assert any(d.Unpack(bad) for d in status.details), status
        assert [v.field for v in bad.field_violations] == ["human"], bad
        print("without human:", e.code().name, e.details(), "| BadRequest:", bad.field_violations[0].field)
    else:
        raise AssertionError("a request without human was verified")

    robot = channel.unary_unary(
        "/reachguard.v1.Verifier/GetRobot",
        request_serializer=lambda m: m.SerializeToString(),
        response_deserializer=RobotInfo.FromString,
    )(GetRobotRequest(), timeout=10)
    assert len(robot.joints) == 6, robot
    print("GetRobot:", robot.name, len(robot.joints), "joints")
    print("python grpcio client: ok")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "127.0.0.1:50051")
