# The two commands of the README:
#   make serve   set up what is missing, then serve the dashboard (release build: the engine at full speed) on
#                http://127.0.0.1:8080
#   make test    set up what is missing, then run every test: native, wasm in Chromium, end-to-end in Chromium
# and, for CI and before a commit:
#   make lint    cargo fmt --check and clippy -D warnings, native and wasm32

SHELL := /bin/bash
export PATH := $(HOME)/.cargo/bin:$(CURDIR)/tests/e2e/node_modules/.bin:$(PATH)
WASM := wasm32-unknown-unknown

.PHONY: serve test test-native test-wasm test-e2e build-web lint setup-serve setup-test

serve: setup-serve
	trunk serve --release --address 127.0.0.1 --port 8080

test: setup-test test-native test-wasm test-e2e

setup-serve:
	@scripts/setup.sh serve

setup-test:
	@scripts/setup.sh test

test-native:
	cargo test --locked

# wasm-bindgen-test in headless Chromium through Debian's chromedriver (options in webdriver.json).
test-wasm:
	CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
	CHROMEDRIVER=$$(command -v chromedriver) \
	cargo test --locked --target $(WASM) --test web

build-web:
	trunk build --release

# Playwright (playwright-core) drives Debian's Chromium against the release build in dist/.
test-e2e: build-web
	npm --prefix tests/e2e test

lint:
	cargo fmt --all -- --check
	cargo clippy --locked --all-targets -- -D warnings
	cargo clippy --locked --all-targets --target $(WASM) -- -D warnings
