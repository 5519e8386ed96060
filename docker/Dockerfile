# fenics_rods container image.
#
# NOTE: there is no docker engine on the dev machines; this file is not built
# in CI.  It mirrors scripts/setup.sh (same system packages, same venv path,
# same pip install) so the two stay interchangeable.
#
# Build from the repo root:  docker build -f docker/Dockerfile -t fenics_rods .
FROM python:3.12-slim-bookworm

# gcc: FFCx JIT compiles C at run time.  EGL/Mesa: pyvista off-screen.
# GLU/X libraries: gmsh.  make/git: developer tasks.
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        gcc libc6-dev \
        libegl1 libegl-mesa0 libgl1-mesa-dri \
        libglu1-mesa libgl1 libxrender1 libxcursor1 libxft2 libxinerama1 \
        make git \
    && rm -rf /var/lib/apt/lists/*

COPY . /opt/fenics_rods
WORKDIR /opt/fenics_rods

# A host .venv copied in by COPY is detected as broken and recreated.
RUN PYTHON=python3.12 bash scripts/setup.sh

ENV PATH=/opt/fenics_rods/.venv/bin:$PATH \
    VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow \
    OMP_NUM_THREADS=1 \
    OPENBLAS_NUM_THREADS=1

CMD ["fenics-rods", "--help"]
