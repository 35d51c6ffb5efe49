# hydrofold image: Debian 13 (trixie) with the FEniCSx 0.9 stack from env/debian-packages.txt.
#   podman/docker build -t hydrofold .      (here: env/check-dockerfile)
#   docker run --rm -v "$PWD/results:/work/results" hydrofold
FROM debian:trixie

ENV DEBIAN_FRONTEND=noninteractive \
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
    OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo \
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

COPY env/debian-packages.txt /tmp/debian-packages.txt
RUN apt-get update \
 && sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' /tmp/debian-packages.txt \
    | xargs apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*

COPY . /opt/hydrofold
# --no-deps: numpy, scipy, mpi4py, petsc4py come from Debian and must not be replaced.
RUN python3 -m pip install --no-deps --no-build-isolation --break-system-packages /opt/hydrofold

# The build proves the image works: the CLI, the free-swelling check and a dolfinx
# hyperelastic solve (JIT, PETSc, MUMPS), serially and on two MPI ranks, and a whole scene
# (gmsh, continuation with stability checks, VTX fields, pyvista snapshots under xvfb).
WORKDIR /opt/hydrofold
ENV HYDROFOLD_SCENES=/opt/hydrofold/scenes
RUN hydrofold --version \
 && python3 -m pytest -q -p no:cacheprovider tests/test_swelling.py tests/solver/test_snes_smoke.py \
 && mpirun -n 2 python3 -m pytest -q -p no:cacheprovider tests/solver/test_snes_smoke.py \
 && hydrofold run strip --quiet --out /tmp/strip && ls /tmp/strip/snapshot_mu-0.01200.png \
 && rm -rf /tmp/strip

WORKDIR /work
CMD ["hydrofold", "run", "square"]
