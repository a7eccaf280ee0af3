# The README's commands. Run as root on Debian; `deps` installs what is missing.
CARGO ?= cargo
APT_PACKAGES := libhdf5-dev pkg-config

.PHONY: figures test lint deps toolchain clean

figures: deps
	$(CARGO) xtask reproduce-figure all

test: deps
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

toolchain:
	@for c in rustfmt clippy; do rustup component list --installed 2>/dev/null | grep -q "^$$c" || rustup component add $$c; done

clean:
	rm -rf cache figures
