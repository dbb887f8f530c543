#!/usr/bin/python3
"""Lists the services a gRPC server exposes through server reflection and
describes one symbol, from a second language (Debian's python3-grpcio).

usage: reflection_probe.py HOST:PORT SYMBOL
Prints one service name per line, then "DESCRIBED <file name>" for SYMBOL.
Exit 3 when grpc_tools is unavailable (the caller skips).
"""
import importlib
import os
import sys
import tempfile

try:
    import grpc
    from grpc_tools import protoc
except ImportError:
    sys.exit(3)


def main():
    address, symbol = sys.argv[1], sys.argv[2]
    out = tempfile.mkdtemp(prefix="locomem-refl-")
    rc = protoc.main(["protoc", "-I/usr/share/grpc-proto", "--python_out=" + out, "--grpc_python_out=" + out,
                      "/usr/share/grpc-proto/grpc/reflection/v1alpha/reflection.proto"])
    if rc != 0:
        sys.exit(4)
    sys.path.insert(0, out)
    # grpc_tools writes grpc/reflection/v1alpha/*.py; import them by path to avoid clashing with the grpc package.
    base = os.path.join(out, "grpc", "reflection", "v1alpha")
    sys.path.insert(0, base)
    pb2 = importlib.import_module("reflection_pb2")
    with open(os.path.join(base, "reflection_pb2_grpc.py")) as f:
        src = f.read().replace("from grpc.reflection.v1alpha import reflection_pb2", "import reflection_pb2")
    grpc_mod = type(sys)("reflection_pb2_grpc")
    exec(compile(src, "reflection_pb2_grpc.py", "exec"), grpc_mod.__dict__)

    channel = grpc.insecure_channel(address)
    stub = grpc_mod.ServerReflectionStub(channel)
    requests = [pb2.ServerReflectionRequest(list_services=""),
                pb2.ServerReflectionRequest(file_containing_symbol=symbol)]
    for resp in stub.ServerReflectionInfo(iter(requests), timeout=20):
        which = resp.WhichOneof("message_response")
        if which == "list_services_response":
            for s in resp.list_services_response.service:
                print(s.name)
        elif which == "file_descriptor_response":
            from google.protobuf import descriptor_pb2
            fd = descriptor_pb2.FileDescriptorProto()
            fd.ParseFromString(resp.file_descriptor_response.file_descriptor_proto[0])
            print("DESCRIBED " + fd.name)
        elif which == "error_response":
            print("ERROR " + resp.error_response.error_message)


if __name__ == "__main__":
    main()
