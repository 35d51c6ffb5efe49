"""The checkpoint's states do not depend on how the mesh is numbered or distributed
(hydrofold.io.checkpoint): a state written on one mesh is read back on the same mesh built
from its cells in another order (so numbered, and on several ranks distributed, otherwise),
for the solid's vector space and the plate's mixed one; another mesh is refused."""

import numpy as np
import pytest

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


def _square_mesh(n: int, permutation_seed: int | None):
    """The unit square in n × n × 2 triangles, its cells handed to dolfinx in a shuffled
    order (``permutation_seed``) or as made; all input on rank 0."""
    import basix.ufl
    import dolfinx
    import ufl
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    x = np.array([[i / n, j / n] for j in range(n + 1) for i in range(n + 1)])
    cells = []
    for j in range(n):
        for i in range(n):
            a, b = j * (n + 1) + i, j * (n + 1) + i + 1
            c, d = a + n + 1, b + n + 1
            cells += [[a, b, d], [a, d, c]]
    cells = np.array(cells, dtype=np.int64)
    if permutation_seed is not None:
        cells = cells[np.random.default_rng(permutation_seed).permutation(len(cells))]
    if comm.rank != 0:
        x, cells = np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64)
    domain = ufl.Mesh(basix.ufl.element("Lagrange", "triangle", 1, shape=(2,)))
    return dolfinx.mesh.create_mesh(comm, cells, x, domain)


def _state(mesh, mixed: bool):
    """A function of x on the solid's (P2 vector) or the plate's (P2 vector × DG0 vector)
    space."""
    import basix.ufl
    import dolfinx

    cell = mesh.basix_cell()
    vector = basix.ufl.element("Lagrange", cell, 2, shape=(3,))
    element = (basix.ufl.mixed_element([vector, basix.ufl.element("DG", cell, 0, shape=(4,))])
               if mixed else vector)
    u = dolfinx.fem.Function(dolfinx.fem.functionspace(mesh, element))
    displacement = lambda x: np.vstack([x[0], x[1] ** 2, x[0] * x[1]])  # noqa: E731
    stretch = lambda x: np.vstack([1 + k * x[0] + x[1] ** 2 for k in range(4)])  # noqa: E731
    if mixed:
        u.sub(0).interpolate(displacement)
        u.sub(1).interpolate(stretch)
    else:
        u.interpolate(displacement)
    u.x.scatter_forward()
    return u


@pytest.mark.parametrize("mixed", [False, True], ids=["solid", "plate"])
def test_a_state_is_read_back_on_the_mesh_numbered_otherwise(shared_tmp, mixed):
    from hydrofold.io.checkpoint import Checkpoint

    folder = shared_tmp("checkpoint")
    written = _state(_square_mesh(6, None), mixed)
    saved = Checkpoint(folder, written, "scene")
    saved.start()
    saved.save_state(0, written.x.petsc_vec)

    expected = _state(_square_mesh(6, permutation_seed=1), mixed)
    u = expected.copy()
    u.x.array[:] = 0.0
    again = Checkpoint(folder, u, "scene")
    assert again._same_dofs()
    assert again.layout != saved.layout  # numbered otherwise: the old check would refuse
    again.load_state(0)
    assert np.allclose(u.x.array, expected.x.array, rtol=0, atol=1e-14)


def test_a_checkpoint_of_another_mesh_is_refused(shared_tmp):
    from hydrofold.io.checkpoint import Checkpoint, CheckpointError
    from hydrofold.solver.continuation import PathCursor
    from hydrofold.solver.stability import Inertia

    folder = shared_tmp("other")
    written = _state(_square_mesh(6, None), mixed=False)
    saved = Checkpoint(folder, written, "scene")
    saved.start()
    saved.save_state(0, written.x.petsc_vec)
    cursor = PathCursor(step=1, load=0.0, h=1e-4, inertia=Inertia(0, 0, 1), records=1,
                        earlier_loads=[], jump_tried_at=None, atol=1e-10)
    saved.save_cursor(cursor, [], [], [], (0, 0, 0))
    with pytest.raises(CheckpointError, match="another mesh"):
        Checkpoint(folder, _state(_square_mesh(5, None), mixed=False), "scene").load()


def test_a_cursor_and_its_earlier_states_are_read_back_and_an_older_cursor_is_refused(
        shared_tmp):
    import json

    from mpi4py import MPI

    from hydrofold.io.checkpoint import Checkpoint, CheckpointError
    from hydrofold.solver.continuation import PathCursor
    from hydrofold.solver.stability import Inertia

    folder = shared_tmp("earlier")
    u = _state(_square_mesh(6, None), mixed=False)
    saved = Checkpoint(folder, u, "scene")
    saved.start()
    saved.save_state(0, u.x.petsc_vec)
    earlier = [u.x.petsc_vec.copy(), u.x.petsc_vec.copy()]
    earlier[0].scale(2.0)
    earlier[1].scale(-3.0)
    cursor = PathCursor(step=3, load=-0.0104, h=1e-4, inertia=Inertia(0, 0, 1), records=1,
                        earlier_loads=[-0.0102, -0.0101], jump_tried_at=None, atol=1e-10)
    saved.save_cursor(cursor, [], [], earlier, (5, 4, 1))
    resumed = Checkpoint(folder, u, "scene").load()
    assert resumed.cursor.earlier_loads == [-0.0102, -0.0101]
    for read, written in zip(resumed.earlier, earlier, strict=True):
        assert np.allclose(read.array, written.array, rtol=0, atol=0)
    MPI.COMM_WORLD.barrier()
    if MPI.COMM_WORLD.rank == 0:  # the cursor as hydrofold wrote it before 2026-12-25
        path = folder / "checkpoint" / "cursor.json"
        data = json.loads(path.read_text())
        data["cursor"]["previous_load"] = data["cursor"].pop("earlier_loads")[0]
        path.write_text(json.dumps(data))
    MPI.COMM_WORLD.barrier()
    with pytest.raises(CheckpointError, match="another version of hydrofold"):
        Checkpoint(folder, u, "scene").load()
