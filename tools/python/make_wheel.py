"""Packs the built sharpmesh package directory into a wheel (PEP 427), with nothing but
the standard library, so the package installs with `python3 -m pip install FILE.whl`
offline (tools/python/CMakeLists.txt runs it; docs/python.md, "Installing").

    make_wheel.py --tag
        prints the wheel's compatibility tag for this interpreter (cp311-cp311-linux_x86_64)
    make_wheel.py --package DIR --version V --output FILE.whl
        writes the wheel of the package in DIR (its .py files and the compiled _core)
"""

import argparse
import base64
import hashlib
import os
import sys
import sysconfig
import zipfile

SUMMARY = ("Conforming Delaunay tetrahedralization of 3D PLCs with small angles "
           "(Rand & Walkington): numpy in, numpy and meshio out")


def tag():
    impl = {"cpython": "cp", "pypy": "pp"}.get(sys.implementation.name, "py")
    version = f"{impl}{sys.version_info[0]}{sys.version_info[1]}"
    soabi = sysconfig.get_config_var("SOABI") or ""
    abi = version if soabi.startswith("cpython-") else soabi.replace("-", "_").replace(".", "_")
    if hasattr(sys, "abiflags") and sys.abiflags and soabi.startswith("cpython-"):
        abi += sys.abiflags
    platform = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return f"{version}-{abi}-{platform}"


def record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def write_wheel(package, version, output):
    wheel_tag = tag()
    files = []
    for name in sorted(os.listdir(package)):
        path = os.path.join(package, name)
        if os.path.isfile(path) and (name.endswith(".py") or name.startswith("_core.")
                                     and name.endswith(".so")):
            with open(path, "rb") as f:
                files.append((f"sharpmesh/{name}", f.read()))
    if not any(n.startswith("sharpmesh/_core.") for n, _ in files):
        sys.exit(f"make_wheel: no compiled _core module in {package}")
    info = f"sharpmesh-{version}.dist-info"
    metadata = "\n".join([
        "Metadata-Version: 2.1",
        "Name: sharpmesh",
        f"Version: {version}",
        f"Summary: {SUMMARY}",
        "Requires-Python: >=3.8",
        "Requires-Dist: numpy",
        "Provides-Extra: meshio",
        "Requires-Dist: meshio; extra == \"meshio\"",
        "",
    ]).encode()
    wheel = "\n".join([
        "Wheel-Version: 1.0",
        "Generator: sharpmesh make_wheel.py",
        "Root-Is-Purelib: false",
        f"Tag: {wheel_tag}",
        "",
    ]).encode()
    files += [(f"{info}/METADATA", metadata), (f"{info}/WHEEL", wheel),
              (f"{info}/top_level.txt", b"sharpmesh\n")]
    record = "\n".join([record_line(n, d) for n, d in files] + [f"{info}/RECORD,,", ""])
    files.append((f"{info}/RECORD", record.encode()))

    os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    temporary = output + ".tmp"
    with zipfile.ZipFile(temporary, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name, data in files:
            entry = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            entry.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            entry.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(entry, data)
    os.replace(temporary, output)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tag", action="store_true", help="print the compatibility tag")
    parser.add_argument("--package", help="the built package directory")
    parser.add_argument("--version", help="the package version")
    parser.add_argument("--output", help="the wheel to write")
    args = parser.parse_args()
    if args.tag:
        print(tag())
        return
    if not (args.package and args.version and args.output):
        parser.error("--package, --version and --output are needed")
    write_wheel(args.package, args.version, args.output)


if __name__ == "__main__":
    main()
