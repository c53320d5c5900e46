#!/usr/bin/env python3
"""The layers of docs/architecture.md, checked on every #include of the tree: each folder may include
the prefixes of its own library and of the libraries below it, and vendor headers (Aravis, libmodbus,
libserialport) appear only in .cpp files of drivers/ and sim/peers/. Exit 1 with every violation named
(file:line, the include and the folder's rule); 0 when the tree keeps to the layers."""
import re
import sys

from tree import root_from_args, sources, verdict

ROOT = root_from_args()

BASE = ["base/"]
BRDF = BASE + ["brdf/"]
GANTRY = BRDF + ["gantry/"]  # gantry/ includes gantry/hw/
# folder -> the project include prefixes its files may use (first match wins: the longest folder first)
RULES = {
    "hw": ["gantry/hw/"],
    "core/base": BASE,
    "core/brdf": BRDF,
    "core/qc": BRDF + ["qc/"],
    "core/gantry": GANTRY,
    "drivers/config": ["gantry/hw/", "drivers/", "base/"],
    "drivers": ["gantry/hw/", "drivers/"],
    "sim/peers": GANTRY + ["sim/", "drivers/config/"],
    "sim": GANTRY + ["sim/"],
    "cli": BASE + ["cli/"],
    "daemon/formats": GANTRY + ["qc/", "gantryd/formats/"],
    "daemon/engine": GANTRY + ["qc/", "sim/", "drivers/", "gantryd/formats/", "gantryd/engine/"],
    "daemon/service": GANTRY + ["qc/", "sim/", "gantryd/formats/", "gantryd/engine/", "gantryd/service/"],
    "daemon/commands": GANTRY + ["qc/", "sim/", "cli/", "gantryd/"],
}
VENDOR = re.compile(r"#include\s*<(arv\.h|modbus\.h|modbus/|libserialport\.h)")
INCLUDE = re.compile(r'#include\s*"([^"]+)"')
PROJECT = ("base/", "brdf/", "qc/", "gantry/", "drivers/", "sim/", "cli/", "gantryd/", "tools/")


def rule_for(rel: str):
    for folder in sorted(RULES, key=len, reverse=True):
        if rel == folder or rel.startswith(folder + "/"):
            return folder, RULES[folder]
    return None, None


def main() -> int:
    bad = []
    checked = 0
    for path in sources(ROOT, ("hw", "core", "drivers", "sim", "cli", "daemon")):
        rel = path.relative_to(ROOT).as_posix()
        folder, allowed = rule_for(rel)
        if folder is None:
            continue
        checked += 1
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if VENDOR.search(line) and not (path.suffix == ".cpp" and (rel.startswith("drivers/") or rel.startswith("sim/peers/"))):
                bad.append(f"{rel}:{n}: {line.strip()}: vendor headers only in .cpp files of drivers/ and sim/peers/")
            m = INCLUDE.search(line)
            if not m or not m.group(1).startswith(PROJECT):
                continue
            inc = m.group(1)
            if not any(inc.startswith(p) for p in allowed):
                bad.append(f"{rel}:{n}: includes \"{inc}\": {folder}/ may include {', '.join(allowed)}")
    return verdict(ROOT, checked, bad, "layer violations")


if __name__ == "__main__":
    sys.exit(main())
