#!/usr/bin/python3
"""Cross-language example client of locomem-prediction (Debian's python3-grpcio).

The gRPC stubs are generated from proto/ at build time into <build>/python
(CMake target locomem_python_stubs); point --stubs (or LOCOMEM_PY_STUBS) there.

  locomem_client.py --target 127.0.0.1:50051 --stubs build/python predict \
      --grid frames.jpg --command "I'm walking" [--session S] [--timestamp T]
  locomem_client.py --target 127.0.0.1:50051 --stubs build/python stream \
      --dataset DIR [--sessions 2] [--limit N]
  locomem_client.py --target 127.0.0.1:50051 --stubs build/python decision EVENT_ID

`decision` prints an answer's decision record (DecisionService.GetDecision):
its indexed fields, the hashed body and the feedback linked to it.

Each result is printed as one JSON line (protobuf JSON mapping, the same
fields as the REST gateway); --pretty prints a human summary instead.

`predict` stamps the event with the current time unless --timestamp is given.
`stream` sends a recording's own times with `replay` set, as locomem-replay
does, so the service checks their order and spacing but not their age.

Every request names its worker session. Without --session (predict) or
--session-prefix (stream) each invocation is a new session
(python-<unix time>-<pid>); pass the same --session to continue one.
"""
import argparse
import json
import os
import sys
import time

RUN_ID = f"{int(time.time())}-{os.getpid()}"


def load_stubs(path):
    if path:
        sys.path.insert(0, path)
    try:
        from google.protobuf import json_format  # noqa: F401
        from locomem.v1 import decisions_pb2, decisions_pb2_grpc, prediction_pb2, prediction_pb2_grpc  # noqa: F401
    except ImportError as e:
        sys.exit(f"locomem_client: cannot import the generated stubs from {path!r}: {e}")
    return prediction_pb2, prediction_pb2_grpc, decisions_pb2, decisions_pb2_grpc


def parse_clock(text):
    """'HH:MM:SS.mmm' -> seconds."""
    h, m, s = text.split(":")
    return int(h) * 3600 + int(m) * 60 + float(s)


def emit(result, pretty):
    from google.protobuf import json_format
    if pretty:
        if result.HasField("error"):
            print(f"{result.session_id} {result.event_id}: ERROR {result.error.status} {result.error.message}")
        else:
            p = result.perception
            print(f"{result.session_id} {result.event_id}: {p.mode_name} (confidence {p.scores.confidence:.2f},"
                  f" refined={result.refined}, guard={result.guard.overridden},"
                  f" needs_confirmation={result.guard.needs_confirmation})")
    else:
        print(json.dumps(json_format.MessageToDict(result)), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--target", default="127.0.0.1:50051")
    ap.add_argument("--stubs", default=os.environ.get("LOCOMEM_PY_STUBS", ""))
    ap.add_argument("--timeout", type=float, default=30.0, help="deadline per call, seconds")
    ap.add_argument("--pretty", action="store_true")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("predict", help="one unary Predict")
    p.add_argument("--grid", required=True, help="3x3 grid image (JPEG/PNG)")
    p.add_argument("--command", required=True)
    p.add_argument("--session", default=f"python-{RUN_ID}", help="worker session (default: a new one)")
    p.add_argument("--timestamp", type=float, default=None,
                   help="capture time, Unix seconds (default: now; the service refuses stale times)")
    s = sub.add_parser("stream", help="replay a dataset directory over one StreamPredict")
    s.add_argument("--dataset", required=True, help="directory with data.json and images/")
    s.add_argument("--sessions", type=int, default=1, help="interleave the events over N sessions")
    s.add_argument("--session-prefix", default=f"py-{RUN_ID}",
                   help="sessions are PREFIX-0..PREFIX-(N-1) (default: new ones)")
    s.add_argument("--limit", type=int, default=0)
    d = sub.add_parser("decision", help="an answer's decision record (DecisionService.GetDecision)")
    d.add_argument("event_id")
    d.add_argument("--namespace", default="", help="LTM namespace (default: the deployment's)")
    args = ap.parse_args()

    pb, pb_grpc, dpb, dpb_grpc = load_stubs(args.stubs)
    import grpc
    options = [("grpc.max_receive_message_length", 64 << 20), ("grpc.max_send_message_length", 64 << 20)]
    with grpc.insecure_channel(args.target, options=options) as channel:
        stub = pb_grpc.PredictionServiceStub(channel)
        try:
            if args.cmd == "decision":
                from google.protobuf import json_format
                record = dpb_grpc.DecisionServiceStub(channel).GetDecision(
                    dpb.GetDecisionRequest(event_id=args.event_id, namespace=args.namespace), timeout=args.timeout)
                print(json.dumps(json_format.MessageToDict(record)), flush=True)
            elif args.cmd == "predict":
                with open(args.grid, "rb") as f:
                    grid = f.read()
                timestamp = time.time() if args.timestamp is None else args.timestamp
                req = pb.PredictRequest(session_id=args.session, timestamp=timestamp,
                                        command=args.command, grid=grid)
                emit(stub.Predict(req, timeout=args.timeout), args.pretty)
            else:
                with open(os.path.join(args.dataset, "data.json")) as f:
                    items = json.load(f)
                if args.limit:
                    items = items[: args.limit]

                def requests():
                    for i, it in enumerate(items):
                        with open(os.path.join(args.dataset, "images", it["id"] + ".jpg"), "rb") as f:
                            grid = f.read()
                        yield pb.PredictRequest(session_id=f"{args.session_prefix}-{i % args.sessions}", event_id=it["id"],
                                                timestamp=parse_clock(it["timestamp_start"]),
                                                command=it["command"], grid=grid, replay=True)

                for result in stub.StreamPredict(requests(), timeout=args.timeout * (1 + len(items))):
                    emit(result, args.pretty)
        except grpc.RpcError as e:
            print(f"locomem_client: {e.code().name}: {e.details()}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
