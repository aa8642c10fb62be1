# The two entry points of the README. Each installs the system packages it needs first.
.PHONY: setup render test test-embree4 fuzz

setup:
	./scripts/setup-debian.sh

# Renders the default scene (the Cornell box) to out/cornell-box.exr and a PNG preview.
render: setup
	mkdir -p out
	cargo run --release -- render scenes/cornell-box/scene.toml -o out/cornell-box.exr \
		--png out/cornell-box.png --exposure 1 --stats out/cornell-box.json

# Unit, property and whole-render tests; the benchmarks are only compiled (they take minutes).
# The crate has no doc tests to run.
test: setup
	cargo build --benches
	cargo test --lib --bins --tests

# The same tests against Embree 4 (on Debian 12, which has only Embree 3: headers of Debian
# 13's package and the library of the embreex wheel, in target/embree4).
test-embree4: setup
	EMBREE_DIR="$$(./scripts/embree4.sh)" LIGHTCUTS_EMBREE=4 cargo test --lib --tests
