"""Builds the trivolve package: the in-process optimizer and the client, with
its gRPC stubs generated at build time.

The optimizer is the Rust crate crates/trivolve-python (PyO3), compiled by
setuptools-rust into `trivolve._native`: cargo builds it from the checkout
this directory is in, so building needs a Rust toolchain besides Python.

The stubs come from a copy of the workspace's proto/ (or, in an sdist, the
copy it carries) compiled by grpcio-tools into the package as `trivolve.v1`;
the .proto files are installed beside them. Nothing generated is committed,
so the client can never drift from the schema it is built from.
"""

import re
import shutil
import tempfile
from importlib import metadata, resources
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist
from setuptools_rust import Binding, RustExtension

HERE = Path(__file__).resolve().parent
# The client uses the Jobs service only; cluster.proto is the workers' API.
PROTOS = ["trivolve/v1/jobs.proto"]


def proto_root() -> Path:
    """Where the .proto files are: an sdist's own copy, else the workspace's."""
    for root in (HERE / "proto", HERE.parent.parent / "proto"):
        if all((root / p).is_file() for p in PROTOS):
            return root
    raise SystemExit(
        f"trivolve: no {PROTOS[0]} under {HERE / 'proto'} or {HERE.parent.parent / 'proto'}; "
        "build from a trivolve checkout (clients/python) or from its sdist"
    )


def generate(out: Path) -> None:
    """Copies the .proto files into `out` and compiles them there (package trivolve.v1)."""
    from grpc_tools import protoc

    root = proto_root()
    for p in PROTOS:
        (out / p).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(root / p, out / p)
    (out / "trivolve" / "v1" / "__init__.py").write_text('"""Generated gRPC stubs of trivolve.v1 (see proto/)."""\n')
    well_known = resources.files("grpc_tools") / "_proto"
    args = ["grpc_tools.protoc", f"-I{out}", f"-I{well_known}"]
    args += [f"--python_out={out}", f"--pyi_out={out}", f"--grpc_python_out={out}"]
    if protoc.main(args + [str(out / p) for p in PROTOS]) != 0:
        raise SystemExit("trivolve: grpc_tools.protoc failed on " + ", ".join(PROTOS))


def requirements() -> list:
    """grpcio and protobuf at least the versions the generated code checks for at import."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        generate(out)
        pb2 = (out / "trivolve/v1/jobs_pb2.py").read_text()
        grpc = (out / "trivolve/v1/jobs_pb2_grpc.py").read_text()
    pb_version = re.search(r"# Protobuf Python Version: (\d+)\.(\d+)\.(\d+)", pb2)
    grpc_version = re.search(r"GRPC_GENERATED_VERSION = '([0-9.]+)'", grpc)
    reqs = []
    # The protobuf runtime must be at least the generator's, within its major version.
    if pb_version:
        major = int(pb_version.group(1))
        reqs.append(f"protobuf>={'.'.join(pb_version.groups())},<{major + 1}")
    else:
        reqs.append("protobuf")
    reqs.append(f"grpcio>={grpc_version.group(1) if grpc_version else metadata.version('grpcio-tools')}")
    # The in-process optimizer's arrays.
    reqs.append("numpy")
    return reqs


class BuildWithStubs(build_py):
    def run(self):
        super().run()
        if not self.dry_run:
            generate(Path(self.build_lib))


class SdistWithProtos(sdist):
    """An sdist carries its copy of the .proto files (proto/), for building anywhere."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        root = proto_root()
        for p in PROTOS:
            dest = Path(base_dir) / "proto" / p
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(root / p, dest)


# The bindings' crate is its own cargo workspace with its own Cargo.lock (not
# in the root workspace: building PyO3 needs a Python interpreter). An sdist
# does not carry the Rust sources: build from a checkout.
NATIVE = RustExtension(
    "trivolve._native",
    path=str(HERE.parent.parent / "crates" / "trivolve-python" / "Cargo.toml"),
    binding=Binding.PyO3,
    args=["--locked"],
)

setup(
    install_requires=requirements(),
    rust_extensions=[NATIVE],
    cmdclass={"build_py": BuildWithStubs, "sdist": SdistWithProtos},
    # The stable ABI (abi3) from Python 3.9 on, as the crate's pyo3 feature says.
    options={"bdist_wheel": {"py_limited_api": "cp39"}},
    zip_safe=False,
)
