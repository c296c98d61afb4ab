"""Shared by the Blender oracle scripts: argument handling and float32 rounding."""
import os
import struct
import sys


def require_blender(name):
    """Imports bpy, or exits 77 (ctest's skip) when the script is not running inside Blender."""
    try:
        import bpy  # noqa: F401
        return bpy
    except ImportError:
        print(f"{name} skipped: run it with blender -b --python", file=sys.stderr)
        sys.exit(77)


def output_dir():
    """The folder after '--' on Blender's command line (created), else the current folder."""
    out = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "."
    os.makedirs(out, exist_ok=True)
    return out


def f32(x):
    """x rounded to float32, as Blender stores key data."""
    return struct.unpack("f", struct.pack("f", x))[0]
