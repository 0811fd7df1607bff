#!/usr/bin/env bash
# simulate and table2 on the test-only gantry with the test-only controller, through a pkmlab
# program that registers both with the public calls alone ($PKMLAB: pkmlab_gantry). Checked
# against closed forms of the gantry's linear loops, not against the program's own output:
#   - with the exact model (factor 1.0) IDC and PBRC (d = 0) cancel the dynamics: e = 0;
#   - the test-only controller, f_x = M (k_p e + k_d e_dot) + G without feedforward, on the exact
#     model leaves e'' + k_d e' + k_p e = x_d'' per axis: along G1 (radius r, angular rate w in
#     x-y; h at 2 w in z) the steady error amplitudes are r w^2 / |k_p - w^2 + i k_d w| and
#     h (2 w)^2 / |k_p - 4 w^2 + 2 i k_d w|, and e_max (the largest axis error) the larger one.
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$PKMLAB" table2 --config tests/gantry/gantry_table2.toml --out "$tmp/t2" > "$tmp/t2.log"
"$PKMLAB" simulate --config tests/gantry/gantry_simulate.toml --out "$tmp/sim" > "$tmp/sim.log"
python3 - "$tmp" <<'PY'
import cmath, json, math, sys
d = sys.argv[1]
rows = json.load(open(d + "/t2/table2.json"))
assert len(rows) == 6, len(rows)
for r in rows:
    assert r["status"] == "ok" and r["stability"]["verdict"] == "stable", r
at = {(r["key"], r["uncertainty_factor"]): r for r in rows}
for key in ("idc", "pbrc"):
    assert at[(key, 1.0)]["e_max_mm"] < 1e-3, (key, at[(key, 1.0)]["e_max_mm"])
kp, kd, r, h, w = 400.0, 40.0, 0.04, 0.02, 2 * math.pi
a_xy = r * w * w / abs(complex(kp - w * w, kd * w))
a_z = h * (2 * w) ** 2 / abs(complex(kp - 4 * w * w, 2 * kd * w))
expected = 1e3 * max(a_xy, a_z)
got = at[("test_pd", 1.0)]["e_max_mm"]
assert abs(got / expected - 1) < 5e-3, (got, expected)
sim = json.load(open(d + "/sim/metrics.json"))
assert sim["status"] == "ok" and sim["controller"] == "test_pd", sim
assert abs(sim["e_max_mm"] / at[("test_pd", 0.8)]["e_max_mm"] - 1) < 1e-9
print(f"gantry: IDC and PBRC exact-model e_max {at[('idc', 1.0)]['e_max_mm']:.2e} and "
      f"{at[('pbrc', 1.0)]['e_max_mm']:.2e} mm; test PD e_max {got:.4f} mm, closed form "
      f"{expected:.4f} mm")
PY
