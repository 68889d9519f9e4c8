#!/usr/bin/env python3
"""Checks a `modlearn reproduce` output folder: the report, every plot and every CSV."""
import csv, math, pathlib, struct, sys

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results")
problems = []

report = out / "REPORT.md"
if not report.exists():
    problems.append("no REPORT.md")
else:
    text = report.read_text()
    for section in ["Summary", "Table I", "Sensitivity", "Figure 2", "Figure 3", "Figure 4", "Section V.C", "Table II", "Table III", "sliding"]:
        if f"## {section}" not in text and f"`{section}`" not in text:
            problems.append(f"REPORT.md has no {section} section")
    for link in [l.split("](")[1].split(")")[0] for l in text.splitlines() if "](plots/" in l]:
        if not (out / link).exists():
            problems.append(f"REPORT.md links a missing {link}")

plots = sorted((out / "plots").glob("*.png"))
if len(plots) < 10:
    problems.append(f"only {len(plots)} PNG plots")
for png in plots:
    data = png.read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n" or len(data) < 5000:
        problems.append(f"{png} is not a non-trivial PNG")
        continue
    w, h = struct.unpack(">II", data[16:24])
    if w < 100 or h < 100:
        problems.append(f"{png} is {w}x{h}")
    svg = png.with_suffix(".svg")
    if not svg.exists() or "<svg" not in svg.read_text()[:500] or svg.stat().st_size < 2000:
        problems.append(f"{svg} missing or empty")

csvs = sorted(out.glob("data/*.csv")) + sorted(out.glob("curves/*.csv"))
if len(csvs) < 40:
    problems.append(f"only {len(csvs)} CSV files")
for path in csvs:
    rows = list(csv.reader(path.open()))
    if len(rows) < 2:
        problems.append(f"{path} has no data rows")
        continue
    header = rows[0]
    if not header or any(not h or not h.replace("_", "").isalnum() for h in header):
        problems.append(f"{path} has a bad header {header}")
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            problems.append(f"{path}:{i} has {len(row)} fields, the header {len(header)}")
            break
        for cell in row[1:]:
            if cell == "":
                continue
            try:
                v = float(cell)
            except ValueError:
                continue
            if not math.isfinite(v):
                problems.append(f"{path}:{i} has a non-finite number {cell}")

if not list(out.glob("configs/*.toml")):
    problems.append("no resolved configs")

if problems:
    print("reproduce output is not well formed:")
    for p in problems:
        print("  -", p)
    sys.exit(1)
print(f"reproduce output OK: {len(plots)} plots, {len(csvs)} CSV files, {report.stat().st_size} bytes of report")
