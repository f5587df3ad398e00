#!/usr/bin/python3
"""Checks the layering of the library (ctest unit.layering).

  check_layers.py SOURCE_DIR LAYER=USED,USED ...

The LAYER=USED arguments are the table of the root CMakeLists.txt (ARCHDEM_LAYER_USES_<layer>): the
layers each layer links directly. A layer may include its own headers and those of every layer it
reaches through the table. Two rules:

 (a) MPI: only src/parallel/ includes <mpi.h> or names an MPI_ symbol (src, include, tests/unit,
     tests/verification, fuzz; comments and string literals do not count).
 (b) Includes: every #include "<dir>/..." of src/ and include/archdem/ names a header of a layer the
     including file's layer may use. A header of include/archdem/ belongs to the layer in
     PUBLIC_HEADER_LAYER below, or else to the layer of its .cpp; src/app/ may include everything.
Prints each violation as file:line: message and exits 1 when there is one.
"""
import re
import sys
from pathlib import Path

# The layer of each public header: the one that implements it (or, for header-only types, the lowest
# layer that needs it). A header X.hpp without a row belongs to the layer whose src/<layer>/X.cpp
# implements it; a header with neither is reported.
PUBLIC_HEADER_LAYER = {
    "types.hpp": "core", "fixed_point.hpp": "core", "materials.hpp": "core", "model.hpp": "core",
    "case.hpp": "core", "communicator.hpp": "core",
    "contact_law.hpp": "physics", "zone_law.hpp": "physics", "energy.hpp": "physics",
    "kernels.hpp": "physics",
    "contact_detection.hpp": "contact",
    "solver.hpp": "solver", "hinges.hpp": "solver",
    "geometry.hpp": "geometry",
    "synthetic.hpp": "build",
    "case_file.hpp": "io",
}
MPI_LAYER = "parallel"
MPI_CHECKED = ["src", "include", "tests/unit", "tests/verification", "fuzz"]
SOURCE_SUFFIXES = {".cpp", ".hpp", ".h", ".cc", ".hh"}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
MPI_SYMBOL = re.compile(r"\bMPI_[A-Za-z_]\w*")


def parse_table(args):
    uses = {}
    for arg in args:
        layer, _, used = arg.partition("=")
        uses[layer] = [u for u in used.split(",") if u]
    return uses


def reachable(uses, layer):
    """The layers `layer` may use: itself and every layer it reaches through the table."""
    seen, todo = {layer}, [layer]
    while todo:
        for used in uses.get(todo.pop(), []):
            if used not in seen:
                seen.add(used)
                todo.append(used)
    return seen


def without_comments(text, keep_strings):
    """`text` with comments (and string and character literals unless keep_strings) blanked; line
    breaks stay, so line numbers do not move."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'" and not keep_strings:
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def source_files(root, top):
    base = root / top
    if not base.is_dir():
        return []
    return sorted(p for p in base.rglob("*") if p.suffix in SOURCE_SUFFIXES and p.is_file())


def check_mpi(root):
    errors = []
    for top in MPI_CHECKED:
        for path in source_files(root, top):
            rel = path.relative_to(root).as_posix()
            if rel.startswith(f"src/{MPI_LAYER}/"):
                continue
            text = path.read_text(errors="replace")
            for no, line in enumerate(without_comments(text, keep_strings=True).splitlines(), 1):
                m = INCLUDE.match(line)
                if m and Path(m.group(2)).name == "mpi.h":
                    errors.append(f"{rel}:{no}: includes <mpi.h>; only src/{MPI_LAYER}/ may (use the Communicator)")
            for no, line in enumerate(without_comments(text, keep_strings=False).splitlines(), 1):
                if not INCLUDE.match(line):
                    for sym in MPI_SYMBOL.findall(line):
                        errors.append(f"{rel}:{no}: uses {sym}; only src/{MPI_LAYER}/ calls MPI (use the Communicator)")
    return errors


def public_header_layers(root, uses):
    """PUBLIC_HEADER_LAYER, completed by the layer of the src/<layer>/X.cpp of each header X.hpp."""
    layers = {}
    for layer in uses:
        for path in source_files(root, f"src/{layer}"):
            if path.suffix == ".cpp":
                layers.setdefault(path.stem + ".hpp", layer)
    layers.update(PUBLIC_HEADER_LAYER)
    return layers


def layer_of_include(target, uses, header_layers):
    """The layer of an #include "target", or None with a reason."""
    head, _, rest = target.partition("/")
    if head == "archdem":
        layer = header_layers.get(rest)
        return (layer, None) if layer else (None, f"include/archdem/{rest} has no layer in "
                                            "PUBLIC_HEADER_LAYER (tests/layering/check_layers.py)")
    if head in uses:
        return head, None
    return None, f'"{target}" is not a header of a layer (src/<layer>/... or archdem/...)'


def check_includes(root, uses):
    errors = []
    files = []
    header_layers = public_header_layers(root, uses)
    for path in source_files(root, "src"):
        files.append((path, path.relative_to(root / "src").parts[0]))
    for path in source_files(root, "include/archdem"):
        layer = header_layers.get(path.name)
        if layer is None:
            errors.append(f"include/archdem/{path.name}:1: no layer in PUBLIC_HEADER_LAYER "
                          "(tests/layering/check_layers.py)")
        files.append((path, layer))
    for path, layer in files:
        rel = path.relative_to(root).as_posix()
        if layer is None:
            continue
        if layer != "app" and layer not in uses:
            errors.append(f"{rel}:1: src/{layer}/ is not a layer of the table (CMakeLists.txt ARCHDEM_LAYERS)")
            continue
        allowed = reachable(uses, layer) if layer != "app" else set(uses)
        text = without_comments(path.read_text(errors="replace"), keep_strings=True)
        for no, line in enumerate(text.splitlines(), 1):
            m = INCLUDE.match(line)
            if not m or m.group(1) != '"':
                continue
            target_layer, why = layer_of_include(m.group(2), uses, header_layers)
            if why:
                errors.append(f"{rel}:{no}: {why}")
            elif target_layer not in allowed:
                errors.append(f'{rel}:{no}: {layer} may not include "{m.group(2)}" (layer {target_layer}); '
                              f"{layer} uses {', '.join(sorted(allowed - {layer})) or 'no other layer'}")
    return errors


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    root = Path(argv[1]).resolve()
    uses = parse_table(argv[2:])
    errors = check_mpi(root) + check_includes(root, uses)
    for e in errors:
        print(e)
    print(f"layering: {len(errors)} violation(s)" if errors else "layering: ok")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
