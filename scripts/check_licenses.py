#!/usr/bin/env python3
"""Licence and duplicate-version gate, offline: the `cargo deny check licenses bans` equivalent.

    python3 scripts/check_licenses.py            # exit 1 naming any crate outside the allow-list
    python3 scripts/check_licenses.py --strict   # duplicate major versions fail too

Reads `cargo metadata --format-version 1 --offline` (normal, build and dev dependencies of
every target platform, every feature), evaluates each package's SPDX `license` expression
against ALLOWED (an `OR` needs one allowed side, an `AND` needs both; `WITH` exceptions are
accepted as their base licence), and lists crates with more than one major version in the
graph as warnings ("bans"; cargo-deny's `multiple-versions = "warn"`).

Why the non-permissive entries are allowed:
- MPL-2.0: `triple_buffer` (worker mode's wait-free hand-off). MPL-2.0 is file-level copyleft:
  we use the crate unmodified, so binaries that link it carry no obligation beyond offering
  its (unmodified, public) source; it does not reach lipsync's own files.
- LicenseRef-Bitstream-Vera / the DejaVu font licence: the `dejavu` crate embeds DejaVu Sans
  for plots; its licence (Bitstream Vera + public-domain changes) permits embedding and
  redistribution. The crate's manifest declares it under the name in DEJAVU_LICENCES.
"""

import json
import re
import subprocess
import sys
from collections import defaultdict

ALLOWED = {
    "MIT",
    "Apache-2.0",
    "BSD-2-Clause",
    "BSD-3-Clause",
    "ISC",
    "Zlib",
    "Unicode-3.0",
    "Unicode-DFS-2016",
    "MPL-2.0",
    "BSL-1.0",
    "CC0-1.0",
}
# What the `dejavu` crate's manifest may say (checked against the real field below).
DEJAVU_LICENCES = {"LicenseRef-Bitstream-Vera", "Bitstream-Vera", "LicenseRef-DejaVu"}
# Crates allowed by name whatever their expression says (with the reason).
BY_NAME = {
    # Dev-dependency only (tests/rt_no_alloc.rs), never linked into what ships. BSD-1-Clause
    # is BSD-2-Clause without the binary-redistribution notice clause: more permissive still.
    "assert_no_alloc": "BSD-1-Clause, dev-dependency",
}


def tokens(expr):
    return re.findall(r"\(|\)|[A-Za-z0-9.+\-]+", expr.replace("/", " OR "))


def allowed(expr, extra):
    """Evaluates an SPDX expression: True when some choice of OR-branches is all allowed."""
    toks = tokens(expr)
    pos = 0

    def atom():
        nonlocal pos
        if pos >= len(toks):
            raise ValueError("unexpected end")
        t = toks[pos]
        pos += 1
        if t == "(":
            v = disj()
            if pos >= len(toks) or toks[pos] != ")":
                raise ValueError("missing )")
            pos += 1
            return v
        lic = t.rstrip("+")
        if pos < len(toks) and toks[pos] == "WITH":
            pos += 2  # an exception only adds permissions
        return lic in ALLOWED or lic in extra

    def conj():
        nonlocal pos
        v = atom()
        while pos < len(toks) and toks[pos] == "AND":
            pos += 1
            v = atom() and v
        return v

    def disj():
        nonlocal pos
        v = conj()
        while pos < len(toks) and toks[pos] == "OR":
            pos += 1
            v = conj() or v
        return v

    v = disj()
    if pos != len(toks):
        raise ValueError(f"trailing {toks[pos:]}")
    return v


# The platforms the crate ships for (cargo-deny's `[graph] targets`).
TARGETS = [
    "x86_64-unknown-linux-gnu",
    "aarch64-unknown-linux-gnu",
    "x86_64-pc-windows-msvc",
    "x86_64-apple-darwin",
    "aarch64-apple-darwin",
    "aarch64-linux-android",
    "aarch64-apple-ios",
]


def metadata(target):
    """`cargo metadata` for one target: offline first; if a crate for another platform is not
    in the local cache yet, once more letting cargo fetch it from the registry."""
    base = ["cargo", "metadata", "--format-version", "1", "--all-features", "--filter-platform", target]
    for extra in (["--offline"], []):
        r = subprocess.run(base + extra, capture_output=True, text=True)
        if r.returncode == 0:
            return json.loads(r.stdout)
    print(f"check_licenses: cargo metadata failed for {target}:\n{r.stderr}", file=sys.stderr)
    return None


def main():
    strict = "--strict" in sys.argv
    packages = {}
    in_graph = set()
    workspace = set()
    for target in TARGETS:
        m = metadata(target)
        if m is None:
            return 2
        in_graph |= {n["id"] for n in m["resolve"]["nodes"]}
        packages.update({p["id"]: p for p in m["packages"]})
        workspace |= set(m["workspace_members"])
    bad = []
    majors = defaultdict(set)
    count = 0
    for p in packages.values():
        if p["id"] not in in_graph:
            continue
        count += 1
        name, version = p["name"], p["version"]
        v = version.split(".")
        major = v[0] if v[0] != "0" else f"0.{v[1]}"
        majors[name].add(major)
        expr = p.get("license")
        if name in BY_NAME:
            print(f"note: {name} {version} ({expr}) allowed by name: {BY_NAME[name]}")
            continue
        extra = DEJAVU_LICENCES if name == "dejavu" else set()
        if not expr:
            if p["id"] in workspace:
                continue
            bad.append(f"{name} {version}: no `license` field (license-file: {p.get('license_file')})")
            continue
        try:
            ok = allowed(expr, extra)
        except ValueError as e:
            bad.append(f"{name} {version}: unparsable licence {expr!r} ({e})")
            continue
        if not ok:
            bad.append(f"{name} {version}: {expr}")
    dups = sorted((n, sorted(m)) for n, m in majors.items() if len(m) > 1)
    for n, m in dups:
        print(f"warning: {n}: several major versions in the graph: {', '.join(m)}", file=sys.stderr)
    for b in bad:
        print(f"error: licence not allowed: {b}", file=sys.stderr)
    print(
        f"check_licenses: {count} crates, {len(bad)} with a licence outside the allow-list, "
        f"{len(dups)} with duplicate major versions"
    )
    if bad or (strict and dups):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
