# flexarm: the two commands of the README, and a few more.
#   make run     set up the Python package (the core only) and run the lesson's benchmark (plots + summary in out/benchmark/)
#   make arm     add the n-joint arm (plant.kind = "flexible_joint", on Pinocchio) to the package make run set up
#   make test    set up everything (the arm included) and run every language's tests
# Python packages live in a virtual environment inside the project (.venv/, made by scripts/setup.sh).
PYTHON ?= $(CURDIR)/.venv/bin/python
export PYTHON

.PHONY: run arm setup test test-% fuzz bench golden fmu-crosscheck clean

run:
	@scripts/setup.sh run
	$(PYTHON) -m flexarm run $(ARGS)
	@$(PYTHON) -c "import flexarm.arm as a; a.available or print('make run: the n-joint arm (plant.kind = flexible_joint) is not built; make arm adds it (about 3 min on 2 idle cores: the Pinocchio wheels and the C++ of the arm)')"

arm:
	@scripts/setup.sh arm

setup:
	scripts/setup.sh all

test:
	scripts/test.sh

test-%:
	scripts/test.sh $*

# The scenario readers' fuzz tests at five times the test suite's depth (after `make test`, which
# builds the C++ harness and the command lines they also drive).
fuzz:
	FLEXARM_FUZZ_DEPTH=5 $(PYTHON) -m pytest -q -n 2 python/tests/test_fuzz_reader.py tests/cross_language/test_cli_fuzz.py

bench:
	@scripts/setup.sh python
	cmake -S cpp -B cpp/build -G Ninja -DCMAKE_BUILD_TYPE=Release -Wno-dev >/dev/null && cmake --build cpp/build --target flexarm-bench
	-cmake --build cpp/build --target flexarm-arm-pd-loop  # the arm rows' plain-PD baseline (only where Pinocchio is found)
	$(PYTHON) bench/bench.py

# The FMI 2.0 FMUs laid out as the FMI Cross-Check rules ask, checked and imported by FMPy and fmusim
# (out/fmu-crosscheck; fmu/README.md says what is compared).
fmu-crosscheck:
	@scripts/setup.sh python fmu
	cmake -S fmu -B fmu/build -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build fmu/build
	$(PYTHON) fmu/crosscheck.py $(ARGS)

golden:
	$(PYTHON) spec/tools/make_golden.py

clean:
	rm -rf cpp/build python/build java/target out bench/results .venv
