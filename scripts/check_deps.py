#!/usr/bin/env python3
"""Checks the module graph of src/ against the architecture (docs/architecture.md, "Module graph").

    scripts/check_deps.py [ROOT]      ROOT: the repository (default: the one holding this script)

Reads every `#include "oad2d/<module>/<file>"` line under ROOT/src/<module>/ and fails (exit 1,
one `file:line: message` per problem on stderr) when
  - a module includes a module that is not in its ALLOWED list below (direct dependencies only:
    what a module reaches through another one it must not include itself);
  - a runtime module includes an offline one (datasets/, synth/, train/): inference links no
    dataset reader and no trainer;
  - a header includes <torch/...> (or <ATen/...>, <c10/...>) without being a private header
    (`*_torch.hpp`), or a public header includes a private one (private headers are not
    installed), or a private header of one module is included by another module than its own
    and train/;
  - a folder of src/ is missing from ALLOWED, or ROOT/CMakeLists.txt's `oad2d_module(NAME DEPS
    ...)` lists other oad2d_ modules than ALLOWED[NAME] (the CMake DEPS and this graph are the
    same data, kept equal here).
PENDING lists known violations that are being removed: they are reported as warnings, not
failures. Python 3 standard library only.
"""
import os
import re
import sys

# The module graph: module -> the modules its files may include (direct dependencies).
# It is the oad2d_module(... DEPS ...) data of CMakeLists.txt; keep both equal.
ALLOWED = {
    "core": [],
    "skeleton": ["core"],
    "eval": ["core"],
    "motion": ["core", "skeleton"],
    "datasets": ["core", "skeleton", "motion"],
    "synth": ["core", "skeleton", "motion", "datasets"],
    "nn": ["core"],
    "tokens": ["core", "motion", "nn"],
    "language": ["core", "motion", "nn", "tokens"],
    "vision": ["core", "skeleton", "nn"],
    "trajectory": ["core", "skeleton", "motion", "nn"],
    "detect": ["core", "skeleton", "motion", "nn", "language"],
    "alerts": ["core"],
    "lift": ["core", "skeleton", "motion", "trajectory", "vision"],
    "pipeline": ["core", "skeleton", "motion", "vision", "lift", "trajectory", "detect", "alerts"],
    "train": ["core", "skeleton", "motion", "datasets", "eval", "nn", "tokens", "language",
              "trajectory", "detect"],
}

# Offline modules: they read datasets or train models. No runtime module may include them.
OFFLINE = {"datasets", "synth", "train"}

# Why an edge is forbidden, where a plain "not in the allowed list" says too little.
REASONS = {
    ("pipeline", "language"): "the pipeline reaches the describer only through detect/ "
                              "(WindowDescriber); model folders are core/model_dir.hpp",
    ("pipeline", "tokens"): "the pipeline reaches the tokenizer only through detect/",
}

# Known violations being fixed (issue #13): (module, included module) -> what remains to do.
# Reported as warnings. Delete an entry once its edge is gone from the sources and CMake.
PENDING = {}

PRIVATE_SUFFIX = "_torch.hpp"
# Private headers that other modules' sources may include besides their own module's.
PRIVATE_READERS = {"train"}

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*[<"]oad2d/([^">]+)[">]')
TORCH_RE = re.compile(r'^\s*#\s*include\s*<(torch|ATen|c10)/')
SOURCE_EXT = (".hpp", ".h", ".cpp", ".cc")
HEADER_EXT = (".hpp", ".h")


def runtime_modules():
    return [m for m in ALLOWED if m not in OFFLINE]


def cmake_deps(path):
    """oad2d_module(NAME DEPS ...) of CMakeLists.txt -> {NAME: set of oad2d_ modules}."""
    text = open(path, encoding="utf-8").read()
    text = re.sub(r"#[^\n]*", "", text)
    out = {}
    for m in re.finditer(r"\boad2d_module\s*\(([^)]*)\)", text):
        words = m.group(1).split()
        if not words or words[0].startswith("$"):
            continue
        deps = {w[len("oad2d_"):] for w in words[1:] if w.startswith("oad2d_")}
        out[words[0]] = deps
    return out


def check(root):
    src = os.path.join(root, "src")
    errors, warnings = [], []
    if not os.path.isdir(src):
        return ["%s: no src/ folder" % root], warnings

    def edge_problem(where, mod, dep, inc):
        if dep == mod:
            return
        if dep not in ALLOWED:
            errors.append("%s: includes oad2d/%s, which is no module of the graph" % (where, inc))
            return
        if dep in ALLOWED[mod]:
            return
        if (mod, dep) in PENDING:
            warnings.append("%s: %s -> %s (pending: %s)" % (where, mod, dep, PENDING[(mod, dep)]))
            return
        why = REASONS.get((mod, dep))
        if not why and dep in OFFLINE and mod not in OFFLINE:
            why = "runtime module %s must not include the offline module %s" % (mod, dep)
        if not why:
            why = "%s may include only %s" % (mod, ", ".join(ALLOWED[mod]) or "itself")
        errors.append("%s: forbidden edge %s -> %s (oad2d/%s): %s" % (where, mod, dep, inc, why))

    for mod in sorted(os.listdir(src)):
        mdir = os.path.join(src, mod)
        if not os.path.isdir(mdir):
            continue
        if mod not in ALLOWED:
            errors.append("src/%s: module not in the allowed graph (scripts/check_deps.py ALLOWED)" % mod)
            continue
        for dirpath, _, files in os.walk(mdir):
            for name in sorted(files):
                if not name.endswith(SOURCE_EXT):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root)
                is_header = name.endswith(HEADER_EXT)
                is_private = name.endswith(PRIVATE_SUFFIX)
                with open(path, encoding="utf-8", errors="replace") as f:
                    lines = f.read().split("\n")
                for no, line in enumerate(lines, 1):
                    where = "%s:%d" % (rel, no)
                    if is_header and not is_private and TORCH_RE.match(line):
                        errors.append("%s: a public header includes %s; LibTorch belongs in .cpp files "
                                      "or private *%s headers" % (where, line.strip(), PRIVATE_SUFFIX))
                    m = INCLUDE_RE.match(line)
                    if not m:
                        continue
                    inc = m.group(1)
                    parts = inc.split("/")
                    if len(parts) < 2:
                        errors.append("%s: include oad2d/%s names no module" % (where, inc))
                        continue
                    dep = parts[0]
                    edge_problem(where, mod, dep, inc)
                    if inc.endswith(PRIVATE_SUFFIX):
                        if is_header and not is_private:
                            errors.append("%s: public header includes the private header oad2d/%s "
                                          "(not installed)" % (where, inc))
                        elif dep != mod and mod not in PRIVATE_READERS:
                            errors.append("%s: oad2d/%s is private to %s/ (and %s)" %
                                          (where, inc, dep, ", ".join(sorted(PRIVATE_READERS))))

    cmake = os.path.join(root, "CMakeLists.txt")
    if os.path.isfile(cmake):
        for mod, deps in sorted(cmake_deps(cmake).items()):
            if mod not in ALLOWED:
                errors.append("CMakeLists.txt: oad2d_module(%s) is not in the allowed graph" % mod)
                continue
            allowed = set(ALLOWED[mod])
            pending = {d for (m, d) in PENDING if m == mod}
            extra = sorted(deps - allowed - pending)
            missing = sorted(allowed - deps)
            for d in sorted((deps - allowed) & pending):
                warnings.append("CMakeLists.txt: oad2d_module(%s) DEPS oad2d_%s (pending: %s)" %
                                (mod, d, PENDING[(mod, d)]))
            if extra or missing:
                errors.append("CMakeLists.txt: oad2d_module(%s) DEPS differ from the allowed graph:%s%s" %
                              (mod, " extra " + ", ".join(extra) if extra else "",
                               " missing " + ", ".join(missing) if missing else ""))
    return errors, warnings


def main(argv):
    if len(argv) > 2 or (len(argv) == 2 and argv[1] in ("-h", "--help")):
        print(__doc__.strip())
        return 0 if len(argv) == 2 else 2
    root = argv[1] if len(argv) == 2 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    errors, warnings = check(root)
    for w in warnings:
        print("warning: " + w, file=sys.stderr)
    for e in errors:
        print(e, file=sys.stderr)
    if errors:
        print("check_deps: %d forbidden dependenc%s (graph: docs/architecture.md, scripts/check_deps.py)" %
              (len(errors), "y" if len(errors) == 1 else "ies"), file=sys.stderr)
        return 1
    print("check_deps: %s: module graph ok (%d modules, %d pending warnings)" %
          (root, len(ALLOWED), len(warnings)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
