"""Contracts the package states about itself, checked on the source text (no dolfinx needed).

* dolfinx 0.9/0.10 differences live in ``hydrofold/compat.py`` only: no other module of the
  package calls the version-specific API that compat.py wraps.
* Every third-party module the package imports is declared in pyproject.toml, or is one of the
  system packages its comment names (the FEniCSx stack from env/debian-packages.txt).
"""

import ast
import io
import re
import sys
import tokenize
import tomllib
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parent.parent
PACKAGE = REPOSITORY / "hydrofold"

#: Version-specific calls (a regular expression on code, comments and strings removed) and the
#: compat.py function to use instead.
VERSION_SPECIFIC = {
    r"\bpetsc\.create_vector\b": "compat.create_vector (0.10 takes a function space)",
    r"\bimport\b.*\bcreate_vector\b": "compat.create_vector (0.10 takes a function space)",
    r"\bgmshio\b": "compat.mesh_from_gmsh (dolfinx.io.gmshio is dolfinx.io.gmsh in 0.10)",
    r"\bdolfinx\.io\.gmsh\b": "compat.mesh_from_gmsh",
    r"\bfrom\s+dolfinx\.io\s+import\b.*\bgmsh\b": "compat.mesh_from_gmsh",
    r"\bmodel_to_mesh\b": "compat.mesh_from_gmsh (0.9 returns a tuple, 0.10 a MeshData)",
    r"(?<!compat)\.interpolation_points\b": "compat.interpolation_points (a method in 0.9, "
                                            "a property in 0.10)",
}

#: Imported by the package but provided by the system (Debian packages), not by pip; imageio
#: (the animation's GIF) comes with python3-pyvista, which depends on python3-imageio.
SYSTEM_MODULES = {"dolfinx", "basix", "ufl", "mpi4py", "petsc4py", "slepc4py", "gmsh",
                  "pyvista", "meshio", "imageio"}


def code_lines(source: str) -> dict[int, str]:
    """Line number → the line's code, without comments and string literals."""
    lines: dict[int, list[str]] = {}
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type in (tokenize.COMMENT, tokenize.STRING) or not token.string.strip():
            continue
        if sys.version_info >= (3, 12) and token.type in (
            tokenize.FSTRING_START, tokenize.FSTRING_MIDDLE, tokenize.FSTRING_END,
        ):
            continue
        lines.setdefault(token.start[0], []).append(token.string)
    return {n: " ".join(parts) for n, parts in lines.items()}


def version_specific_calls(source: str) -> list[tuple[int, str, str]]:
    """(line, code, what to use instead) for each version-specific call in ``source``."""
    found = []
    for number, code in code_lines(source).items():
        joined = re.sub(r"\s*\.\s*", ".", code)  # tokens come back as "petsc . create_vector"
        for pattern, instead in VERSION_SPECIFIC.items():
            if re.search(pattern, joined):
                found.append((number, code, instead))
    return found


def package_sources() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("snippet", [
    "b = dolfinx.fem.petsc.create_vector(L)",
    "from dolfinx.fem.petsc import create_vector",
    "from dolfinx.io import gmshio",
    "from dolfinx.io import gmsh as gmshio",
    "import dolfinx.io.gmsh",
    "mesh, ct, ft = io.gmshio.model_to_mesh(model, comm, 0)",
    "points = V.element.interpolation_points()",
])
def test_scanner_finds_version_specific_calls(snippet):
    assert version_specific_calls(snippet + "\n")


@pytest.mark.parametrize("snippet", [
    "b = compat.create_vector(L)",
    "mesh = compat.mesh_from_gmsh(gmsh.model, comm)",
    "points = compat.interpolation_points(Q)",
    "import gmsh",
    "x = 1  # dolfinx.fem.petsc.create_vector(L) would not do in 0.10",
    '"""Calls dolfinx.io.gmshio.model_to_mesh through compat."""',
])
def test_scanner_ignores_compat_calls_comments_and_strings(snippet):
    assert version_specific_calls(snippet + "\n") == []


def test_version_specific_calls_only_in_compat():
    offences = []
    for path in package_sources():
        if path == PACKAGE / "compat.py":
            continue
        for number, code, instead in version_specific_calls(path.read_text()):
            offences.append(f"{path.relative_to(REPOSITORY)}:{number}: {code}  → use {instead}")
    assert not offences, "dolfinx-version-specific calls outside compat.py:\n" + "\n".join(
        offences)


def test_compat_defines_every_replacement():
    tree = ast.parse((PACKAGE / "compat.py").read_text())
    defined = {node.name for node in tree.body if isinstance(node, ast.FunctionDef)}
    named = {re.match(r"compat\.(\w+)", instead).group(1)
             for instead in VERSION_SPECIFIC.values()}
    assert named <= defined


def imported_modules(path: Path) -> set[str]:
    """Top-level names of the absolute imports in ``path``."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_third_party_imports_are_declared():
    pyproject = tomllib.loads((REPOSITORY / "pyproject.toml").read_text())
    declared = {re.split(r"[\s<>=!~\[;]", d)[0].lower()
                for d in pyproject["project"]["dependencies"]}
    imported = set().union(*(imported_modules(p) for p in package_sources()))
    third_party = imported - set(sys.stdlib_module_names) - {"hydrofold"}
    undeclared = sorted(third_party - declared - SYSTEM_MODULES)
    assert not undeclared, f"imported but not in pyproject's dependencies: {undeclared}"


def test_license_file_matches_pyproject():
    pyproject = tomllib.loads((REPOSITORY / "pyproject.toml").read_text())
    assert pyproject["project"]["license"] == {"text": "MIT"}
    text = (REPOSITORY / "LICENSE").read_text()
    assert text.startswith("MIT License") and "the hydrofold developers" in text
