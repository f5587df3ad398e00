#!/usr/bin/python3
"""Checks that check_layers.py finds each kind of violation (ctest unit.layering_finds_violations).

  test_check_layers.py

Builds small source trees in a temporary directory, one violation each, and asserts that the checker
exits 1 and names the file and line; a clean tree must pass. Without this, a checker that had stopped
seeing anything would pass unit.layering forever.
"""
import subprocess
import sys
import tempfile
from pathlib import Path

CHECKER = Path(__file__).with_name("check_layers.py")
TABLE = ["core=", "physics=core", "solver=physics", "io=solver", "parallel=io"]
CLEAN = {
    "src/core/model.cpp": '#include "archdem/model.hpp"\n',
    "src/solver/solver.cpp": '#include "archdem/kernels.hpp"\n#include "archdem/model.hpp"\n',
    "src/parallel/comm.cpp": '#define OMPI_SKIP_MPICXX 1\n#include <mpi.h>\n#include "io/results_writer.hpp"\n'
                             "int r() { int x; MPI_Comm_rank(MPI_COMM_WORLD, &x); return x; }\n",
    "src/io/results_writer.hpp": "// no MPI here: MPI_Allreduce is in src/parallel\n#pragma once\n",
    "include/archdem/model.hpp": "#pragma once\n",
    "include/archdem/kernels.hpp": '#pragma once\n#include "archdem/model.hpp"\n',
    "include/archdem/servo.hpp": "#pragma once\n",  # no row: its layer is that of src/solver/servo.cpp
    "src/solver/servo.cpp": '#include "archdem/servo.hpp"\n',
}
# Each case: the file to add (path, text) and the start of the line the checker must report for it
# (file:line: what).
VIOLATIONS = [
    ("src/io/results_writer.cpp", "#include <cstdio>\n#include <mpi.h>\n", "src/io/results_writer.cpp:2: includes <mpi.h>"),
    ("src/solver/halo.cpp", '#include "openmpi/mpi.h"\n', "src/solver/halo.cpp:1: includes <mpi.h>"),
    ("src/core/x.cpp", '  #  include   "mpi.h"  // spaced\n', "src/core/x.cpp:1: includes <mpi.h>"),
    ("include/archdem/kernels.hpp", "#pragma once\n#include <mpi.h>\n", "include/archdem/kernels.hpp:2: includes <mpi.h>"),
    ("tests/unit/test_x.cpp", "int n() {\n  return MPI_Wtime();\n}\n", "tests/unit/test_x.cpp:2: uses MPI_Wtime"),
    ("src/io/summary.cpp", "int r() { int x; MPI_Comm_rank(MPI_COMM_WORLD, &x); return x; }\n",
     "src/io/summary.cpp:1: uses MPI_Comm_rank"),
    ("src/solver/step.cpp", '#include "archdem/model.hpp"\n#include "parallel/decomposition.hpp"\n',
     "src/solver/step.cpp:2: solver may not include"),
    ("src/physics/law.cpp", '#include "io/results_writer.hpp"\n', "src/physics/law.cpp:1: physics may not include"),
    ("src/core/sum.cpp", '#include "archdem/kernels.hpp"\n', "src/core/sum.cpp:1: core may not include"),
    ("src/physics/damp.cpp", '#include "archdem/servo.hpp"\n', "src/physics/damp.cpp:1: physics may not include"),
    ("include/archdem/orphan.hpp", "#pragma once\n", "include/archdem/orphan.hpp:1: no layer"),
    ("src/unknown/a.cpp", "int a;\n", "src/unknown/a.cpp:1: src/unknown/ is not a layer"),
]


def run_checker(files):
    with tempfile.TemporaryDirectory() as root:
        for rel, text in files.items():
            path = Path(root) / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        done = subprocess.run([sys.executable, str(CHECKER), root, *TABLE], capture_output=True, text=True)
        return done.returncode, done.stdout


def main():
    failures = []
    code, out = run_checker(CLEAN)
    if code != 0:
        failures.append(f"clean tree: exit {code}, expected 0:\n{out}")
    for rel, text, expected in VIOLATIONS:
        code, out = run_checker({**CLEAN, rel: text})
        if code != 1 or not any(line.startswith(expected) for line in out.splitlines()):
            failures.append(f"{rel}: exit {code}, expected 1 and a line starting {expected!r}:\n{out}")
    for f in failures:
        print(f)
    print(f"check_layers: {len(VIOLATIONS) + 1 - len(failures)} of {len(VIOLATIONS) + 1} trees judged right")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
