"""Import and parse of a 7-DOF arm's URDF, each in a fresh interpreter.

Run with ``python benchmarks/urdf_import.py [--repeat R]``. Times the URDF
importer (``manipulability.importers.load_urdf``, standard-library XML) and
yourdfpy (which imports a mesh library), both after the general builder
``manipulability.multibody`` (and with it numpy and scipy.linalg) is imported, so
only the import of the loader and the parse count; prints the best of ``R`` fresh
processes and their ratio, and the cold total from an empty interpreter.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

PANDA = Path(__file__).resolve().parents[1] / "tests" / "data" / "panda.urdf"

COLD = f"""
import time
t = time.perf_counter()
from manipulability.importers import load_urdf
load_urdf({str(PANDA)!r}, tips="panda_hand_tcp")
print(time.perf_counter() - t)
"""
OURS = f"""
import time, numpy, manipulability.multibody
t = time.perf_counter()
from manipulability.importers import load_urdf
load_urdf({str(PANDA)!r}, tips="panda_hand_tcp")
print(time.perf_counter() - t)
"""
YOURDFPY = f"""
import time, numpy, manipulability.multibody
t = time.perf_counter()
import yourdfpy
yourdfpy.URDF.load({str(PANDA)!r}, build_scene_graph=False, load_meshes=False,
                   build_collision_scene_graph=False, load_collision_meshes=False)
print(time.perf_counter() - t)
"""


def _best(code: str, repeat: int) -> float:
    return min(float(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                    text=True, check=True).stdout) for _ in range(repeat))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    ours = _best(OURS, args.repeat)
    cold = _best(COLD, args.repeat)
    print(f"load_urdf (import + parse of panda.urdf): {ours * 1e3:8.1f} ms   "
          f"(from an empty interpreter, numpy and scipy.linalg included: {cold * 1e3:.0f} ms)")
    try:
        ref = _best(YOURDFPY, args.repeat)
    except subprocess.CalledProcessError:
        print("yourdfpy: not installed")
        return
    print(f"yourdfpy  (import + parse of panda.urdf): {ref * 1e3:8.1f} ms   "
          f"ratio {ref / ours:.1f}x")


if __name__ == "__main__":
    main()
