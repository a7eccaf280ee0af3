# The README's commands. Run as root on Debian; `deps` installs what is missing.
CARGO ?= cargo
APT_PACKAGES := libhdf5-dev pkg-config
# The Slurm tests' local cluster (tests/slurm/start-local-slurm.sh) and the MP4 half of
# the movie test (ffmpeg).
TEST_APT_PACKAGES := slurm-wlm munge procps ffmpeg

.PHONY: figures test lint deps deps-test toolchain clean

figures: deps
	$(CARGO) xtask reproduce-figure all

test: deps deps-test
	$(CARGO) test --workspace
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
	    echo "installing Debian packages for the Slurm and movie tests:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing \
	      || echo "could not install$$missing: the Slurm tests and the MP4 half of the movie test will skip"; \
	  fi; \
	fi

toolchain:
	@for c in rustfmt clippy; do rustup component list --installed 2>/dev/null | grep -q "^$$c" || rustup component add $$c; done

clean:
	rm -rf cache figures
