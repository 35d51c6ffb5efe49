"""Scenes: geometry + materials + loading path in mu + support + solver and output settings.

A scene is one TOML file in ``scenes/`` (documented key by key in docs/scenes.md); its
``geometry`` key names a file in ``geometries/`` (relative to the scene file). Every table
maps onto a dataclass here or in the modules it configures, so the defaults live in one place.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hydrofold.bilayer.analytic import TABLE1, swelling_stretch
from hydrofold.bilayer.layers import ACTIVE, PLATE_WET_FACES, LayerMaterials, wet_layers
from hydrofold.config import (
    ConfigError,
    choice,
    choices_list,
    from_table,
    load_toml,
    positive,
)
from hydrofold.geometry import PlateGeometry, check_holes, geometry_table, stacks
from hydrofold.materials import (
    DEFAULT_MATERIALS,
    EigenstrainParameters,
    ElasticParameters,
    GelParameters,
)
from hydrofold.overrides import apply, split_overrides
from hydrofold.solver.settings import (
    BlendControl,
    ContinuationSettings,
    PlateSettings,
    StepControl,
)
from hydrofold.swelling import free_swelling_stretch

REPOSITORY = Path(__file__).resolve().parent.parent


@dataclass(frozen=True, kw_only=True)
class _MuPath:
    """The ends of a gel scene's path in mu (by kT); a base of :class:`GelLoading` so that
    these keys come first in its messages."""

    mu_start: float
    mu_end: float


@dataclass(frozen=True, kw_only=True)
class GelLoading(StepControl, _MuPath):
    """``[loading]`` of a gel scene (``kind = "mu"``, the default): the path in the solvent's
    chemical potential mu (by kT) from ``mu_start`` to ``mu_end`` and its step control
    (:class:`~hydrofold.solver.settings.StepControl`, steps in mu)."""

    #: Which side of a bifurcation to follow: "+" (the switching push that raises
    #: ``branch_point``, u_z > 0, is tried first), "-" (the one that lowers it) or "either"
    #: (the critical modes' sum as SLEPc signs it, then its negative).
    branch: str = choice(("either", "+", "-"), "either")
    #: Geometry point whose u_z decides ``branch`` (default: the first tracked point).
    branch_point: str = ""

    def __post_init__(self) -> None:
        if self.mu_start == self.mu_end:
            raise ValueError(f"the mu path does not move: mu_start = mu_end = {self.mu_start}")
        super().__post_init__()

    def continuation(self) -> ContinuationSettings:
        """The path as continuation settings (load = mu)."""
        return ContinuationSettings(load_start=self.mu_start, load_end=self.mu_end,
                                    load_name="mu", **self.control())


@dataclass(frozen=True, kw_only=True)
class EigenstretchLoading(StepControl):
    """``[loading] kind = "eigenstretch"``: the uniform swelling eigenstretch λs of every
    eigenstrain material (the PEGDA of the free-swelling plates, the paper's "constant
    volume expansion") from ``stretch_start`` to ``stretch_end`` (default: the equilibrium
    swelling of Table 1, Eq. 5), with the stability check and branch switching of the gels.
    ``pushes``: the switching directions, ``modes`` (the critical modes, ±) or ``cylinders``
    (u_z fields bending the current cap into cylinders about y, then x: the cap → cylinder
    bifurcation of a plate with :class:`Support` kind ``mirror``)."""

    stretch_start: float = 1.0
    stretch_end: float | None = None
    pushes: str = choice(("modes", "cylinders"), "modes")
    step: float = 0.004
    min_step: float = 1e-6
    max_step: float = 0.02
    bisection_tol: float = 1e-5
    max_switch_attempts: int = 2

    def __post_init__(self) -> None:
        for name in ("stretch_start", "stretch_end"):
            value = getattr(self, name)
            if value is not None and not value > 0:
                raise ValueError(f"{name} must be > 0, got {value}")
        if self.stretch_start == self.end:
            raise ValueError(f"the stretch path does not move: stretch_start = stretch_end "
                             f"= {self.stretch_start}")
        super().__post_init__()

    @property
    def end(self) -> float:
        """``stretch_end``, or the equilibrium swelling stretch of Table 1."""
        if self.stretch_end is not None:
            return self.stretch_end
        return float(swelling_stretch(TABLE1.C0, TABLE1))

    def continuation(self) -> ContinuationSettings:
        """The path in λs as continuation settings."""
        return ContinuationSettings(load_start=self.stretch_start, load_end=self.end,
                                    load_name="stretch", **self.control())


@dataclass(frozen=True, kw_only=True)
class WaterLoading(BlendControl):
    """``[loading] kind = "water"``: the plate put into water at t = 0 through its
    ``wet_faces``; water diffuses into the PEGDA (Table 1's D, C0, Ω; ``diffusion_steps``
    implicit Euler steps between two times) and at each of the ``times`` (s, increasing) the
    plate's equilibrium under the PEGDA's λs(x, t) is found, the λs field blended from the
    last time's (step control: :class:`~hydrofold.solver.settings.BlendControl`)."""

    times: list[float]
    wet_faces: list[str] = field(default_factory=lambda: ["top", "bottom"])
    diffusion_steps: int = positive(40)

    def __post_init__(self) -> None:
        if not self.times:
            raise ValueError("times: at least one time (s) is needed")
        if any(not t > 0 for t in self.times) or any(
                b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError(f"times must be > 0 s and increasing, got {self.times}")
        super().__post_init__()


#: ``[loading] kind`` → its table.
LOADINGS = {"mu": GelLoading, "eigenstretch": EigenstretchLoading, "water": WaterLoading}
Loading = GelLoading | EigenstretchLoading | WaterLoading


def branch_point(settings: SceneFile) -> str:
    """The geometry point whose u_z decides a gel path's ``branch`` ("" if none)."""
    loading = settings.loading
    if isinstance(loading, GelLoading) and loading.branch_point:
        return loading.branch_point
    return settings.output.track[0] if settings.output.track else ""


def loading_kind(loading: Loading) -> str:
    """The ``[loading] kind`` of a loading (a key of :data:`LOADINGS`)."""
    return next(k for k, cls in LOADINGS.items() if type(loading) is cls)


@dataclass(frozen=True)
class Measure:
    """``[[measure]]``: what a run measures on every state, written to measures.csv.

    * ``curvature``: the fibre-rotation curvature (1/mm, per reference length) of the band
      from ``start`` to ``end`` (in-plane, mm), ``half_width`` wide on each side
      (:class:`hydrofold.bilayer.measure.Part`).
    * ``helix``: the band's bending and twist rates and the helix they make (radius, pitch,
      angle).
    * ``centre_curvature``: the principal curvatures and bending axis of the bottom face at
      the centre, from a quartic fit of its nodes within ``fit_radius`` mm.
    """

    kind: str = choice(("curvature", "helix", "centre_curvature"))
    name: str = ""
    start: tuple[float, float] = (0.0, 0.0)
    end: tuple[float, float] = (0.0, 0.0)
    half_width: float = 0.5
    spacing: float = positive(0.5)  # mm between the band's sections
    fit_radius: float = positive(1.5)

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("name: every measure needs a name (its columns in measures.csv)")
        if self.kind in ("curvature", "helix"):
            if self.start == self.end:
                raise ValueError(f"measure {self.name!r}: start and end must differ")
            if not self.half_width > 0:
                raise ValueError(f"measure {self.name!r}: half_width must be > 0, got "
                                 f"{self.half_width}")


#: The faces a ``symmetry`` support can hold, and the displacement component it holds there.
SYMMETRY_FACES = {"x_min": 0, "x_max": 0, "y_min": 1, "y_max": 1}


@dataclass(frozen=True)
class Support:
    """How the plate is held (built by :func:`hydrofold.problem.support_conditions`).

    The point supports remove the six rigid motions and nothing else (the self-equilibrated
    swelling meets no reaction); their nodes are those nearest the points named here, at
    height ``z`` (default: the first layer interface; ``mirror``: the bottom face).

    * ``rigid`` (the paper's): the 3-2-1 support: u = 0 at ``centre``; u_y = u_z = 0 at
      ``arm`` mm along x; u_z = 0 at ``arm`` mm along y.
    * ``mirror``: keeps a state mirror-symmetric about the line x = centre_x exactly (the
      polygon plates): u = 0 at ``centre`` on the bottom, u_x = 0 above it on the top face,
      u_x = u_z = 0 at ``arm`` mm along y on the bottom.
    * ``midplanes``: keeps both mirrors x and y about ``centre`` (the strips): u = 0 at
      ``centre``, u_x = u_y = 0 above it on the top face, u_y = 0 at ``arm`` mm along x.
    * ``symmetry``: the mirror conditions u·n = 0 on the straight outline ``faces`` (a
      quarter or half model: ``x_min``/``x_max`` hold u_x, ``y_min``/``y_max`` u_y) and
      u_z = 0 at ``centre``.
    * ``clamp``: u = 0 on the named ``faces`` (bottom, top, outline, a hole's name, holes).

    ``held``: in-plane points (mm) where, in addition, u_z = 0 on the bottom face (bending
    imposed about the line through them).
    """

    kind: str = choice(("rigid", "mirror", "midplanes", "symmetry", "clamp"), "rigid")
    centre: tuple[float, float] = (0.0, 0.0)
    z: float | None = None
    arm: float = positive(1.0)
    faces: list[str] = field(default_factory=list)
    held: list[tuple[float, float]] = field(default_factory=list)


@dataclass(frozen=True)
class Imperfection:
    """The classic alternative to branch switching: a small dead force at a named point
    (geometry ``points``, at height ``z``, default the first interface) that breaks the
    symmetry, so the path bends smoothly onto one branch. Force in N (MPa·mm²)."""

    point: str
    force: tuple[float, float, float]
    z: float | None = None


#: Formats of the exported folded shapes (``[output] export_formats``; meshio's names).
EXPORT_FORMATS = ("stl", "ply")


@dataclass(frozen=True)
class Output:
    """What a run writes besides path.csv, critical.json and run.json."""

    track: list[str] = field(default_factory=list)  # geometry point names, tracked at z
    track_z: float | None = None  # height of tracked nodes (default: first interface)
    snapshots: list[float] = field(default_factory=list)  # loads (mu, λs, t) of PNG snapshots
    #: loads of the deformed shapes drawn side by side in sequence.png (FIG. 2(b))
    sequence: list[float] = field(default_factory=list)
    fields: bool = True  # VTX time series of displacement, J and stress
    fields_every: int = positive(1)  # write every n-th path state
    animation: bool = True  # folding.gif: the deformed plate along the path
    animation_frames: int = positive(60)  # at most this many frames (states spread by load)
    #: loads of the folded shapes exported as surfaces (shape_<load>.stl, .ply)
    export: list[float] = field(default_factory=list)
    export_formats: list[str] = choices_list(EXPORT_FORMATS, EXPORT_FORMATS)

    #: end the run (complete) at the first state where the plate passes through itself
    stop_at_self_contact: bool = False
    #: the pictures (snapshots, sequence, animation) draw the displacement this many times:
    #: small deflections made visible; titles say so; tables, fields, exports stay true
    magnify: float = positive(1.0)

    def __post_init__(self) -> None:
        if self.export and not self.export_formats:
            raise ValueError(f"export_formats: empty, so the export loads {self.export} "
                             f"would write nothing; give some of {', '.join(EXPORT_FORMATS)}")


@dataclass(frozen=True)
class SolverSettings:
    quadrature_degree: int = positive(4)
    #: PETSc options (without prefix) overriding the Newton defaults, e.g. snes_rtol.
    petsc: dict[str, str | float | int | bool] = field(default_factory=dict)
    eigenvalues: int = positive(2)  # eigenpairs computed at a critical point (nearest zero)


@dataclass(frozen=True)
class MeshOverride:
    """Optional overrides of the geometry's [mesh] (refinement studies, CI-size runs, the
    plate model's triangles: ``structured = false`` with a ``symmetry``)."""

    size: float | None = None
    rim_size: float | None = None
    structured: bool | None = None
    symmetry: list[str | float] | None = None


#: The mechanics a scene runs on (``[model] kind``; ``auto`` picks by :func:`choose_model`).
MODEL_KINDS = ("solid", "plate", "auto")
#: The thickness against the outline's smaller extent up to which ``auto`` picks the plate:
#: the plate model is validated there (the square, 0.2 / 10 mm: μ_c within 1 % of the solid,
#: the folded shape within 0.5 % of the size; benchmarks/RESULTS.md, 2026-12-23).
PLATE_MAX_SLENDERNESS = 0.02
#: The thickness against the outline's largest extent beyond which ``kind = "plate"`` is
#: refused: a block, not a plate or a strip. The plate has no transverse shear, which adds
#: about 2.6 (t/L)² (E/G) of a bending deflection (Timoshenko), a few % at t/L = 0.1 and
#: growing with its square; strips narrower than they are thick (the S strip, 0.32 of its
#: width, 1 % from the solid) bend along their length, which this measure keeps.
PLATE_MAX_THICKNESS = 0.1
#: The supports the plate model takes: each removes the rigid motions only (no reaction to
#: the swelling), so the plate holds its mid-surface by the 3-2-1 support for all three.
PLATE_SUPPORTS = ("rigid", "mirror", "midplanes")


@dataclass(frozen=True)
class Model:
    """``[model]``: ``solid``, the 3D solid (Q2 hexahedra through each layer,
    :mod:`hydrofold.model`), ``plate``, the stack's mid-surface (Kirchhoff–Love on P2
    triangles, :mod:`hydrofold.plate`; gel scenes with band rims and a reaction-free
    support), discretised by ``[model.plate]``, or ``auto`` (the default:
    :func:`choose_model`)."""

    kind: str = choice(MODEL_KINDS, "auto")
    plate: PlateSettings = field(default_factory=PlateSettings)


def choose_model(settings: SceneFile, geometry: PlateGeometry) -> tuple[str, str]:
    """The model a scene runs on and why: its ``[model] kind``, or for ``auto`` the plate
    where it is validated (a gel scene with band rims only, a reaction-free support, an
    unstructured mesh, thickness / size at most PLATE_MAX_SLENDERNESS), else the solid."""
    kind = settings.model.kind
    if kind != "auto":
        return kind, f'[model] kind = "{kind}"'
    if geometry.thickness_profile is not None:
        return "plate", "auto: a thickness profile (the solid's stack is uniform)"
    extent = np.ptp(geometry.outline.polyline(), axis=0).min()
    slenderness = geometry.thickness / extent
    reasons = []
    if not isinstance(settings.loading, GelLoading):
        reasons.append("not a gel scene")
    if any(rim.is_beam for rim in geometry.rims):
        reasons.append("beam rims")
    if settings.support.kind not in PLATE_SUPPORTS:
        reasons.append(f"support {settings.support.kind!r}")
    if geometry.mesh.structured:
        reasons.append("a structured mesh (the plate meshes triangles)")
    if slenderness > PLATE_MAX_SLENDERNESS:
        reasons.append(f"thickness / size {slenderness:.3g} > {PLATE_MAX_SLENDERNESS}")
    if reasons:
        return "solid", "auto: " + ", ".join(reasons)
    return "plate", (f"auto: thickness / size {slenderness:.3g} <= {PLATE_MAX_SLENDERNESS}, "
                     "a gel scene with band rims and a reaction-free support")


@dataclass(frozen=True)
class SceneFile:
    """The raw tables of a scene file (materials resolved separately)."""

    name: str
    geometry: str
    loading: Loading
    description: str = ""
    materials: dict[str, dict] = field(default_factory=dict)
    support: Support = field(default_factory=Support)
    output: Output = field(default_factory=Output)
    solver: SolverSettings = field(default_factory=SolverSettings)
    mesh: MeshOverride = field(default_factory=MeshOverride)
    model: Model = field(default_factory=Model)
    imperfection: Imperfection | None = None
    measure: list[Measure] = field(default_factory=list)


@dataclass(frozen=True)
class Scene:
    """A scene ready to run: the file's settings, the geometry and all material parameters."""

    path: Path
    sha256: str
    settings: SceneFile
    geometry: PlateGeometry
    materials: dict[str, GelParameters | ElasticParameters | EigenstrainParameters]

    @property
    def name(self) -> str:
        return self.settings.name

    @property
    def model(self) -> tuple[str, str]:
        """The model the scene runs on and why (:func:`choose_model`)."""
        return choose_model(self.settings, self.geometry)


#: Material kinds of a ``[materials.NAME]`` table and their parameters.
MATERIAL_KINDS = {"gel": GelParameters, "elastic": ElasticParameters,
                  "eigenstrain": EigenstrainParameters}


def default_materials() -> dict[str, GelParameters | ElasticParameters | EigenstrainParameters]:
    """Materials a scene may use without defining them: the first paper's gel, film and rim,
    and the second paper's PEGDA (swelling, an eigenstrain material) and PPGDMA (Table 1's
    E1, E2 with ν = 0.49)."""
    return {**DEFAULT_MATERIALS, **LayerMaterials.of().by_name()}


def material_kind(material) -> str:
    """The ``kind`` of a material's parameters (a key of :data:`MATERIAL_KINDS`)."""
    return next(k for k, cls in MATERIAL_KINDS.items() if isinstance(material, cls))


def _material_uses(geometry: PlateGeometry) -> dict[str, str]:
    """Every material name the geometry uses → the first key that names it."""
    uses: dict[str, str] = {}
    for i, layer in enumerate(geometry.layers):
        uses.setdefault(layer.material, f"layers[{i}].material")
    for j, rim in enumerate(geometry.rims):
        uses.setdefault(rim.material, f"rims[{j}].material")
    for r, region in enumerate(geometry.regions):
        for layer, name in region.materials.items():
            uses.setdefault(name, f"regions[{r}].materials.{layer}")
    return uses


def _resolve_materials(table: dict[str, dict], where: str, needed: set[str]):
    """[materials.NAME] tables over the defaults (:func:`default_materials`); ``kind`` = gel |
    elastic | eigenstrain."""
    defaults = default_materials()
    materials = {}
    for name in sorted(needed | set(table)):
        values = dict(table.get(name, {}))
        default = defaults.get(name)
        kind = values.pop("kind", None)
        if kind is None:
            if default is None:
                raise ConfigError(f"{where}.{name}: unknown material; give kind = "
                                  f"{' | '.join(MATERIAL_KINDS)} and its parameters "
                                  f"(defaults exist for {', '.join(defaults)})")
            kind = material_kind(default)
        if kind not in MATERIAL_KINDS:
            raise ConfigError(f"{where}.{name}.kind: {kind!r} is not one of "
                              f"{', '.join(MATERIAL_KINDS)}")
        cls = MATERIAL_KINDS[kind]
        base = dataclasses.asdict(default) if isinstance(default, cls) else {}
        materials[name] = from_table(cls, {**base, **values}, f"{where}.{name}")
    return materials


def scene_file(table: dict, where: str) -> SceneFile:
    """A scene file's tables as a :class:`SceneFile` (``[loading]`` by its ``kind``); ``where``
    (the file) prefixes every message."""
    if isinstance(table.get("loading"), dict):
        table = {**table, "loading": _loading(table["loading"], f"{where}.loading")}
    return from_table(SceneFile, table, where)


def _loading(table: dict, where: str) -> Loading:
    """The ``[loading]`` table as the dataclass of its ``kind`` (default ``mu``)."""
    values = dict(table)
    kind = values.pop("kind", "mu")
    if not isinstance(kind, str) or kind not in LOADINGS:
        raise ConfigError(f"{where}.kind: {kind!r} is not one of {', '.join(LOADINGS)}")
    return from_table(LOADINGS[kind], values, where)


def find_scene(name_or_path: str) -> Path:
    """A scene file path, or a scene name looked up in ./scenes, $HYDROFOLD_SCENES and the
    source tree's scenes/."""
    candidate = Path(name_or_path)
    if candidate.suffix == ".toml" or os.sep in name_or_path:
        if not candidate.is_file():
            raise ConfigError(f"{candidate}: no such scene file")
        return candidate
    roots = [Path.cwd() / "scenes", REPOSITORY / "scenes"]
    if os.environ.get("HYDROFOLD_SCENES"):  # e.g. the Docker image's /opt/hydrofold/scenes
        roots.insert(1, Path(os.environ["HYDROFOLD_SCENES"]))
    for root in roots:
        if (root / f"{name_or_path}.toml").is_file():
            return root / f"{name_or_path}.toml"
    available = sorted({p.stem for root in roots for p in root.glob("*.toml")})
    raise ConfigError(f"no scene named {name_or_path!r}; available: {', '.join(available)}")


def load_scene(name_or_path: str, overrides: Sequence[tuple[str, Any]] = ()) -> Scene:
    """Read and check a scene and its geometry; every problem is a ConfigError.
    ``overrides``: (dotted key, value) changes to the scene file or, for keys starting
    ``geometry.``, to its geometry file (:mod:`hydrofold.overrides`), made before the
    checks; the scene's hash covers them."""
    path = find_scene(name_or_path)
    raw = path.read_bytes()
    scene_overrides, geometry_overrides = split_overrides(overrides)
    settings = scene_file(apply(load_toml(path), scene_overrides, str(path)), str(path))
    geometry_path = (path.parent / settings.geometry).resolve()
    geometry = from_table(PlateGeometry,
                          apply(geometry_table(geometry_path), geometry_overrides,
                                str(geometry_path)), str(geometry_path))
    if overrides:
        raw += repr(list(overrides)).encode()
    changed = {key: value for key, value in dataclasses.asdict(settings.mesh).items()
               if value is not None}
    try:
        if changed:
            geometry = dataclasses.replace(  # the geometry's checks run again
                geometry, mesh=dataclasses.replace(geometry.mesh, **changed))
        check_holes(geometry)
    except ValueError as err:
        raise ConfigError(f"{geometry_path}: {err}"
                          f"{f' (with [mesh] of {path})' if changed else ''}") from None
    uses = _material_uses(geometry)
    known = set(settings.materials) | set(default_materials())
    for name, where in uses.items():
        if name not in known:
            raise ConfigError(
                f"{geometry_path}: {where}: no material named {name!r}; define "
                f"[materials.{name}] in {path} (kind = {' | '.join(MATERIAL_KINDS)}) or use "
                f"one of {', '.join(sorted(known))}")
    materials = _resolve_materials(settings.materials, f"{path}: [materials]", set(uses))
    for j, rim in enumerate(geometry.rims):
        if rim.is_beam and not isinstance(materials[rim.material], ElasticParameters):
            raise ConfigError(f"{geometry_path}: rims[{j}].material: a beam is made of an "
                              f"elastic material (E, nu); {rim.material!r} is a "
                              f"{type(materials[rim.material]).__name__}")
    used = {n: m for n, m in materials.items() if n in uses}
    _check_loading(settings.loading, used, geometry, path)
    _check_names(settings, geometry, path)
    _check_model(settings, geometry, used, path)
    return Scene(path, hashlib.sha256(raw).hexdigest(), settings, geometry, materials)


def _check_model(settings: SceneFile, geometry: PlateGeometry, used: dict,
                 path: Path) -> None:
    """What the chosen model cannot express is refused. The solid has a uniform stack and
    λs uniform through each layer. The plate runs gel scenes (mu), uniform swelling
    (eigenstretch) and water scenes (wet through the bottom and top faces) on triangles,
    with band rims, held by a reaction-free support (at the mid-surface)."""
    kind, why = choose_model(settings, geometry)
    if kind == "solid":
        linear = sorted(n for n, m in used.items() if isinstance(m, EigenstrainParameters)
                        and m.through_thickness == "linear")
        what = ((["the geometry's thickness_profile"] if geometry.thickness_profile else [])
                + ([f"materials {linear} with through_thickness = \"linear\""] if linear
                   else []))
        if what:
            raise ConfigError(f"{path}: [model]: the solid ({why}) cannot express "
                              f"{' and '.join(what)}; use kind = \"plate\"")
        return
    where = f"{path}: [model] kind = \"plate\""
    length = float(np.ptp(geometry.outline.polyline(), axis=0).max())
    if geometry.thickness > PLATE_MAX_THICKNESS * length:
        raise ConfigError(f"{where}: the geometry is {geometry.thickness:g} mm thick on "
                          f"{length:g} mm, more than {PLATE_MAX_THICKNESS:g} of its length: a "
                          "block, not a plate; use kind = \"solid\" or \"auto\"")
    loading = settings.loading
    if isinstance(loading, WaterLoading):
        sides = [f for f in loading.wet_faces if f not in PLATE_WET_FACES]
        if sides:
            raise ConfigError(f"{where}: [loading].wet_faces {sides}: on the plate water "
                              f"enters through {' and '.join(map(repr, PLATE_WET_FACES))} only")
    if geometry.mesh.structured:
        raise ConfigError(f"{where}: the plate meshes triangles; set [mesh] structured = "
                          "false (with a symmetry, e.g. symmetry = [\"x=0\", \"y=x\"])")
    if settings.support.kind not in PLATE_SUPPORTS:
        raise ConfigError(f"{where}: [support] kind = {settings.support.kind!r}: the plate "
                          f"takes kind = {' | '.join(PLATE_SUPPORTS)} (held at its centre "
                          "by the 3-2-1 support)")
    beams = [j for j, rim in enumerate(geometry.rims) if rim.is_beam]
    if beams:
        raise ConfigError(f"{where}: rims {beams} are beams (a section); the plate has band "
                          "rims (width) only")
    if isinstance(loading, WaterLoading):
        names = ["the layers", *(f"region {r.name!r}" for r in geometry.regions)]
        for name, stack in zip(names, stacks(geometry).values()):
            try:
                wet_layers(stack, geometry.thickness, settings.model.plate.z_points,
                           loading.wet_faces)
            except ValueError as err:
                raise ConfigError(f"{where}: {name}: {err}; use kind = \"solid\"") from None


def _check_loading(loading: Loading, used: dict, geometry: PlateGeometry, path: Path) -> None:
    """The loading must drive something: a gel (mu), a uniformly swelling eigenstrain
    material and no gel (eigenstretch), the PEGDA and wet faces that exist (water)."""
    gels = [n for n, m in used.items() if isinstance(m, GelParameters)]
    swelling = [n for n, m in used.items() if isinstance(m, EigenstrainParameters)]
    if isinstance(loading, GelLoading) and not gels:
        raise ConfigError(f"{path}: no layer or rim is made of a gel, so mu drives nothing")
    if isinstance(loading, GelLoading):
        for name in gels:
            for key in ("mu_start", "mu_end"):
                try:
                    free_swelling_stretch(getattr(loading, key), used[name].Nv, used[name].chi)
                except ValueError as err:  # beyond the gel's last free-swelling state
                    raise ConfigError(f"{path}: [loading].{key}: the gel {name!r} has no "
                                      f"equilibrium there ({err})") from None
    if not isinstance(loading, GelLoading) and gels:
        raise ConfigError(f"{path}: [loading] kind = eigenstretch/water drives eigenstrain "
                          f"materials; gels {gels} need kind = \"mu\"")
    if isinstance(loading, EigenstretchLoading) and not swelling:
        raise ConfigError(f"{path}: [loading] kind = \"eigenstretch\": no layer is made of "
                          f"an eigenstrain material (e.g. pegda), so λs drives nothing")
    if isinstance(loading, WaterLoading):
        if ACTIVE not in used:
            raise ConfigError(f"{path}: [loading] kind = \"water\": no layer is made of "
                              f"{ACTIVE!r}, the material that takes up water")
        faces = geometry.face_names()
        bad = [f for f in loading.wet_faces if f not in faces]
        if bad:
            raise ConfigError(f"{path}: [loading].wet_faces: no face named {bad}; faces are "
                              f"{', '.join(faces)}")


def _check_names(settings: SceneFile, geometry: PlateGeometry, path: Path) -> None:
    faces = geometry.face_names()
    support = settings.support
    if support.kind in ("clamp", "symmetry"):
        allowed = faces if support.kind == "clamp" else [f for f in faces
                                                         if f in SYMMETRY_FACES]
        if not support.faces:
            raise ConfigError(f"{path}: [support] kind = \"{support.kind}\" needs faces "
                              f"(of {', '.join(allowed) or 'none for this outline'})")
        bad = [f for f in support.faces if f not in allowed]
        if bad:
            raise ConfigError(f"{path}: [support].faces: no face named {bad}"
                              f"{' for a symmetry support' if support.kind == 'symmetry' else ''}"
                              f"; faces are {', '.join(allowed) or 'none for this outline'}")
    if settings.imperfection and settings.imperfection.point not in geometry.points:
        raise ConfigError(f"{path}: [imperfection].point: no point named "
                          f"{settings.imperfection.point!r}; the geometry defines "
                          f"{', '.join(geometry.points) or 'none'}")
    loading = settings.loading
    if isinstance(loading, GelLoading) and loading.branch != "either":
        point = branch_point(settings)
        if point not in geometry.points:
            raise ConfigError(f"{path}: [loading].branch_point: "
                              f"{'no point named ' + repr(point) if point else 'not set'} "
                              f"(branch = {loading.branch!r} needs one, or a tracked point); "
                              f"the geometry defines {', '.join(geometry.points) or 'none'}")
    bad = [p for p in settings.output.track if p not in geometry.points]
    if bad:
        raise ConfigError(f"{path}: [output].track: no point named {bad}; the geometry "
                          f"defines {', '.join(geometry.points) or 'none'}")
