#!/usr/bin/env python3
"""--schema, --dump-config, run.log and config.resolved.json (docs/config.md §6), checked
with the built executables:
  - every tool's --schema is a valid draft 2020-12 schema, and every shipped config in
    configs/ validates against its tool's schema; a misspelt key, a wrong type and a value out
    of range are rejected by it;
  - fem_driver study, fem_driver dns and rve_size_study: a misspelt key and a wrong type in
    one of their shipped configs are rejected, and their --dump-config validates;
  - --dump-config prints the config with its defaults, valid against the schema and a fixed
    point (dumping the dump gives it back); a bad value is the reader's one-line error;
  - a fem_driver run writes run.log (info lines even under --log-level warn) and
    config.resolved.json (the dump) into output.dir.
Usage: config_schema_test.py --bin BUILD/bin --source SOURCE_DIR
"""
import argparse
import copy
import json
import pathlib
import subprocess
import sys
import tempfile

import jsonschema

# Which tool reads the configs of each folder of configs/ (a config with a `compare` key is
# fem_driver compare's).
TOOLS = {
    "rve": ["rve_generator"],
    "fem": ["fem_driver"],
    "campaigns": ["rve_sampler"],
    "studies": ["fem_driver", "study"],
    "dns": ["fem_driver", "dns"],
    "identification": ["rve_size_study"],  # but for the campaign below
}
SPECIAL = {
    "identification/representativeness.json": ["rve_sampler"],
}
# For each tool read from configs/ by a reader of its own beside the run: a shipped config,
# a misspelt key and a wrong type in it (a JSON path and the value put there).
MISTAKES = [
    (["fem_driver", "study"], "studies/fig6_reduced.json", [("modse", ["dem"]), ("plot.scirpt", "x.py")],
     [("boundaries", "relaxed"), ("output.vtu", "yes")]),
    (["fem_driver", "dns"], "dns/plate_cubic.json", [("specimen.hlaf_width", 0.5), ("tractoin", 1.0e6)],
     [("traction", "1e6"), ("section_widths", 0.02)]),
    (["rve_size_study"], "identification/size_study.json", [("lattice.szies", [5]), ("outptu", "x.json")],
     [("lattice.sizes", 5), ("delta", "1e-6")]),
]

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def run(bin_dir, tool, *arguments, cwd=None):
    command = [str(bin_dir / tool[0])] + tool[1:] + [str(a) for a in arguments]
    return subprocess.run(command, capture_output=True, text=True, cwd=cwd, timeout=120)


def schema_of(bin_dir, tool, cache={}):
    key = tuple(tool)
    if key not in cache:
        result = run(bin_dir, tool, "--schema")
        check(result.returncode == 0, f"{' '.join(tool)} --schema: exit {result.returncode}: {result.stderr.strip()}")
        cache[key] = json.loads(result.stdout) if result.returncode == 0 else None
    return cache[key]


def tool_of(configs, path):
    relative = path.relative_to(configs).as_posix()
    if relative in SPECIAL:
        return SPECIAL[relative]
    tool = TOOLS[path.parent.relative_to(configs).parts[0]]
    if tool == ["fem_driver"] and "compare" in json.loads(path.read_text()):
        return ["fem_driver", "compare"]
    return tool


def rejected(schema, document):
    return not jsonschema.Draft202012Validator(schema).is_valid(document)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", required=True, type=pathlib.Path)
    parser.add_argument("--source", required=True, type=pathlib.Path)
    args = parser.parse_args()
    configs = args.source / "configs"

    # 1. Every shipped config against its tool's schema.
    validated = 0
    for path in sorted(configs.rglob("*.json")):
        if "meshes" in path.parts:
            continue
        tool = tool_of(configs, path)
        if tool is None:
            continue
        schema = schema_of(args.bin, tool)
        if schema is None:
            continue
        jsonschema.Draft202012Validator.check_schema(schema)
        errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(json.loads(path.read_text())), key=str)
        check(not errors, f"{path.relative_to(args.source)} against {' '.join(tool)} --schema: "
                          + "; ".join(f"{'/'.join(map(str, e.path))}: {e.message}" for e in errors[:3]))
        validated += 1
    print(f"{validated} shipped configs validated")
    expected = sum(1 for p in configs.rglob("*.json") if "meshes" not in p.parts)
    check(validated == expected >= 22, f"{validated} configs validated of the {expected} shipped (expected 22 at least)")

    # 2. The schema rejects what the reader rejects.
    fem = json.loads((configs / "fem/hole_elastic.json").read_text())
    fem_schema = schema_of(args.bin, ["fem_driver"])
    rve = json.loads((configs / "rve/cubic_5x5.json").read_text())
    rve_schema = schema_of(args.bin, ["rve_generator"])
    if fem_schema and rve_schema:
        typo = copy.deepcopy(fem); typo["solver"]["tolerence"] = 1e-8
        check(rejected(fem_schema, typo), "fem schema accepts solver.tolerence")
        typo = copy.deepcopy(fem); typo["outptu"] = {}
        check(rejected(fem_schema, typo), "fem schema accepts a top-level outptu")
        wrong = copy.deepcopy(fem); wrong["loading"]["steps"] = 1.5
        check(rejected(fem_schema, wrong), "fem schema accepts loading.steps = 1.5")
        wrong = copy.deepcopy(fem); wrong["solver"]["tolerance"] = -1.0
        check(rejected(fem_schema, wrong), "fem schema accepts solver.tolerance = -1")
        wrong = copy.deepcopy(fem); wrong["solver"]["linear"] = "lu"
        check(rejected(fem_schema, wrong), "fem schema accepts solver.linear = lu")
        missing = copy.deepcopy(fem); del missing["output"]
        check(rejected(fem_schema, missing), "fem schema accepts a config without output")
        check(fem_schema["properties"]["solver"]["properties"]["max_iterations"].get("default") is not None,
              "fem schema: solver.max_iterations has no default")
        wrong = copy.deepcopy(rve); wrong["packing"]["type"] = "hexagon"
        check(rejected(rve_schema, wrong), "rve schema accepts packing.type = hexagon")
        wrong = copy.deepcopy(rve); wrong["packing"]["radius"] = 0.0
        check(rejected(rve_schema, wrong), "rve schema accepts packing.radius = 0")

    # 3. The study, the DNS and the size study: their schemas reject a misspelt key and a
    # wrong type, and accept their --dump-config.
    def put(document, dotted, value):
        out = copy.deepcopy(document)
        *parents, last = dotted.split(".")
        at = out
        for key in parents:
            at = at[key]
        at[last] = value
        return out

    for tool, name, typos, wrong_types in MISTAKES:
        schema = schema_of(args.bin, tool)
        if schema is None:
            continue
        document = json.loads((configs / name).read_text())
        check(not rejected(schema, document), f"{' '.join(tool)} schema rejects {name}")
        for dotted, value in typos + wrong_types:
            check(rejected(schema, put(document, dotted, value)),
                  f"{' '.join(tool)} schema accepts {name} with {dotted} = {value!r}")
        result = run(args.bin, tool, "--dump-config", configs / name)
        check(result.returncode == 0, f"{' '.join(tool)} --dump-config {name}: {result.stderr.strip()}")
        if result.returncode == 0:
            dumped = json.loads(result.stdout)
            check(not rejected(schema, dumped), f"{' '.join(tool)}: the dump of {name} fails its schema")
            check(dumped != document or tool == ["rve_size_study"],
                  f"{' '.join(tool)} --dump-config {name} added no default")

    with tempfile.TemporaryDirectory() as scratch:
        scratch = pathlib.Path(scratch)
        # 4. --dump-config: defaults filled in, valid, a fixed point.
        result = run(args.bin, ["fem_driver"], "--dump-config", configs / "fem/hole_elastic.json")
        check(result.returncode == 0, f"fem_driver --dump-config: {result.stderr.strip()}")
        dumped = json.loads(result.stdout) if result.returncode == 0 else {}
        solver = dumped.get("solver", {})
        check(solver.get("max_iterations") is not None and solver.get("acceleration") == "none"
              and solver.get("tolerance") == 1e-10,
              f"fem_driver --dump-config: solver = {solver} (expected the given tolerance and every default)")
        check(dumped.get("output", {}).get("vtu") is True, "fem_driver --dump-config: no output.vtu default")
        if fem_schema:
            check(not rejected(fem_schema, dumped), "the dump of hole_elastic.json fails the fem schema")
        (scratch / "dumped.json").write_text(json.dumps(dumped))
        again = run(args.bin, ["fem_driver"], "--dump-config", scratch / "dumped.json")
        check(again.returncode == 0 and json.loads(again.stdout) == dumped, "fem_driver --dump-config is not a fixed point")
        result = run(args.bin, ["rve_generator"], "--dump-config", configs / "rve/cubic_5x5.json")
        check(result.returncode == 0 and rve_schema is not None and not rejected(rve_schema, json.loads(result.stdout)),
              f"rve_generator --dump-config: {result.stderr.strip()}")
        result = run(args.bin, ["fem_driver"], "--dump-config", configs / "fem/hole_elastic.json",
                     "--set", "solver.tolerance=-1")
        check(result.returncode == 1 and "solver.tolerance" in result.stderr and len(result.stderr.splitlines()) == 1,
              f"a bad value under --dump-config: expected the reader's one-line error, got {result.stderr!r}")

        # 5. A run's folder: run.log at info level (stderr at warn) and config.resolved.json.
        out = scratch / "run"
        result = run(args.bin, ["fem_driver"], configs / "fem/hole_elastic.json", "--log-level", "warn",
                     "--set", "mesh.n_radial=4", "--set", "mesh.n_circumferential=8",
                     "--set", "mesh.allow_coarse_hole=true", "--set", "mesh.allow_thin_ligament=true",
                     "--set", f"output.dir={out}", "--set", "output.vtu=false")
        check(result.returncode == 0, f"fem_driver run: {result.stderr.strip()}")
        log = (out / "run.log").read_text() if (out / "run.log").exists() else ""
        check("[info] fem_driver:" in log, f"run.log has no info line of the run: {log[:300]!r}")
        check("[info]" not in result.stderr, "--log-level warn printed info lines on stderr")
        resolved_path = out / "config.resolved.json"
        resolved = json.loads(resolved_path.read_text()) if resolved_path.exists() else {}
        check(resolved.get("mesh", {}).get("n_radial") == 4 and resolved.get("solver", {}).get("max_iterations")
              is not None, f"config.resolved.json lacks the override or a default: {resolved}")
        check(not (out / "failed").exists(), "the run left a failed/ folder")

    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
