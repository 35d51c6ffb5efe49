"""The schema without the FE stack: scene and geometry files are read and checked by modules
that import nothing of FEniCSx, so a bare Python with NumPy/SciPy validates them."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parent.parent
FE_STACK = ("dolfinx", "ufl", "petsc4py", "gmsh", "basix", "mpi4py")

#: Runs in a fresh interpreter in which importing any FE_STACK module raises ImportError.
CHECK = textwrap.dedent("""
    import sys
    from importlib.abc import MetaPathFinder

    BLOCKED = {blocked!r}

    class Blocker(MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ImportError(f"{{name}} is blocked: the schema must not need it")
            return None

    sys.meta_path.insert(0, Blocker())

    from pathlib import Path

    import hydrofold.config
    from hydrofold.geometry import check_holes, load_geometry
    from hydrofold.scene import load_scene

    root = Path({root!r})
    scenes = sorted((root / "scenes").glob("*.toml"))
    geometries = sorted((root / "geometries").glob("*.toml"))
    assert scenes and geometries
    for path in scenes:
        load_scene(str(path))
    for path in geometries:
        check_holes(load_geometry(path))
    loaded = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED)
    assert not loaded, loaded
    print(len(scenes), "scenes", len(geometries), "geometries")
""")


def test_scenes_and_geometries_load_without_the_fe_stack():
    code = CHECK.format(blocked=FE_STACK, root=str(REPOSITORY))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPOSITORY),
                                                      env.get("PYTHONPATH")]))
    done = subprocess.run([sys.executable, "-c", code], cwd=REPOSITORY, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    count = len(list((REPOSITORY / "scenes").glob("*.toml")))
    assert done.stdout.startswith(f"{count} scenes")
