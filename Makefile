# The README's commands. Run as root on Debian; `deps` installs what is missing.
CARGO ?= cargo
APT_PACKAGES := libhdf5-dev pkg-config
# The Slurm tests' local cluster (tests/slurm/start-local-slurm.sh), the MP4 half of
# the movie test (ffmpeg) and the Python that runs VTK's own XDMF reader in
# tests/xdmf.rs and xarray for tests/self_describing.rs (python3-venv; vtk, h5py,
# numpy, xarray and h5netcdf go into TEST_PYTHON).
TEST_APT_PACKAGES := slurm-wlm munge procps ffmpeg python3 python3-venv chromium fonts-dejavu-core librsvg2-bin poppler-utils
TEST_PYTHON := target/test-python

.PHONY: figures movies test lint deps deps-test toolchain clean

figures: deps
	$(CARGO) xtask reproduce-figure all

# The movies of Fig. 2a (the diamonds forming) and of Fig. 2d's axial wave,
# beside the figures (the gallery links them); runs computed if missing.
movies: deps
	$(CARGO) xtask movie fig2a-surface
	$(CARGO) xtask movie fig2d-kymograph --point "axial wave"
	$(CARGO) xtask movie fig2d-kymograph --point "2d point"
	$(CARGO) xtask report

# The attack list (tests/attack.rs) runs on its own so that its table of
# attempts and outcomes is printed. Tests build in the release profile, the
# one `cargo xtask` (and so `make figures` and regression-check) uses: one
# build of the workspace instead of a second, optimised dev build of every
# dependency (on a fresh clone of this 2-core machine that build was ~10 min).
test: deps deps-test
	$(CARGO) test --release --workspace -- --skip the_attack_list
	$(CARGO) test --release -p workspace-tests --test attack -- --nocapture
	$(CARGO) xtask regression-check

lint: deps toolchain
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

deps:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi
	@command -v $(CARGO) >/dev/null || { echo "cargo not found: install Rust stable (https://rustup.rs)"; exit 1; }

# Only as root (a user's machine may lack sudo; the Slurm tests then skip,
# saying why).
deps-test:
	@if [ "$$(id -u)" = 0 ]; then \
	  missing=""; for p in $(TEST_APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	  if [ -n "$$missing" ]; then \
	    echo "installing Debian packages for the Slurm, movie, gallery and figure-file tests:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing \
	      || echo "could not install$$missing: the Slurm tests and the MP4 half of the movie test will skip, the gallery and figure-file tests will fail"; \
	  fi; \
	fi
	@if [ ! -x $(TEST_PYTHON)/bin/python3 ] || ! $(TEST_PYTHON)/bin/python3 -c "import vtk, h5py, numpy, xarray, h5netcdf" 2>/dev/null; then \
	  echo "installing vtk, h5py, numpy, xarray, h5netcdf into $(TEST_PYTHON) for the ParaView and xarray tests"; \
	  { python3 -m venv $(TEST_PYTHON) && $(TEST_PYTHON)/bin/pip install -q --no-cache-dir vtk h5py numpy xarray h5netcdf; } \
	    || echo "could not install the Python test modules: tests/xdmf.rs and the xarray test will skip"; \
	fi

toolchain:
	@for c in rustfmt clippy; do rustup component list --installed 2>/dev/null | grep -q "^$$c" || rustup component add $$c; done

clean:
	rm -rf cache figures
