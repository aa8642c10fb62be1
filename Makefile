# The two entry points of the README. Each installs the system packages it needs first.
.PHONY: setup render test test-embree4 fuzz

setup:
	./scripts/setup-debian.sh

# Renders the default scene (the Cornell box) with lightcuts to out/cornell-box.exr, a PNG
# preview and its statistics, then brute force on 2,000 seeded pixels (exact, and quick), and
# says how far lightcuts is from it there.
render: setup
	mkdir -p out
	cargo build --release
	@echo "render: lightcuts (threshold 0.02, the scene's 4608 area-light samples)"
	./target/release/lightcuts render scenes/cornell-box/scene.toml -o out/cornell-box.exr \
		--method lightcuts --png out/cornell-box.png --exposure 1 --stats out/cornell-box.json
	@echo "render: brute force, the exact sum over every light, on 2000 seeded pixels"
	./target/release/lightcuts render scenes/cornell-box/scene.toml -o out/brute-2000px.sparse \
		--method brute --pixels 2000 --quiet
	@echo "render: lightcuts against brute force on those pixels:"
	./target/release/lightcuts compare out/brute-2000px.sparse out/cornell-box.exr

# Unit, property and whole-render tests; the benchmarks are only compiled (they take minutes).
# The crate has no doc tests to run.
test: setup
	cargo build --benches
	cargo test --lib --bins --tests

# The same tests against Embree 4 (on Debian 12, which has only Embree 3: headers of Debian
# 13's package and the library of the embreex wheel, in target/embree4).
test-embree4: setup
	EMBREE_DIR="$$(./scripts/embree4.sh)" LIGHTCUTS_EMBREE=4 cargo test --lib --tests
