#!/usr/bin/env bash
# The paper's particle as a material (issue 14): UCS, Brazilian tensile strength, their ratio, E and nu
# of the impact scenario's bonded material at the default resolution, x0.75 and x1.5, with R_B as
# printed (0.6 mm) and R_B proportional to r, with each failure-physics option on, and calibrated by
# material_scale at the loop's fitted factor.
# Usage: bash scripts/material_table.sh [BUILD_DIR] [OUT_DIR]   -> OUT_DIR/material_table.md, .json
set -euo pipefail
build="${1:-build}"; out="${2:-material_table}"
bin="$build/crushlab"; here="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out"
classes=(red_dark_green blue_light_green green_brown pink_black crack)
each() { local s=""; for c in "${classes[@]}"; do s+=" --material-set bond_classes.$c.$1"; done; echo "$s"; }
res() {  # sub-sphere radii x $1 (R_B as printed)
  python3 -c "print('--material-set cohesive_particle.sub_radii_m=[%r,%r]' % (6.0e-4 * $1, 5.0e-4 * $1))"
}
rows=(
  "base|Table 3 as printed (R_B 0.6 mm), x1||check"
  "r075|x0.75 (finer), R_B 0.6 mm|$(res 0.75)|"
  "r150|x1.5 (coarser), R_B 0.6 mm|$(res 1.5)|"
  "r075p|x0.75, R_B prop. r (0.45 mm)|$(res 0.75) $(each disc_radius_m=4.5e-4)|"
  "r150p|x1.5, R_B prop. r (0.9 mm)|$(res 1.5) $(each disc_radius_m=9.0e-4)|"
  "mc30|(a) mohr_coulomb_bond, phi_b 30 deg|$(each law=mohr_coulomb_bond) $(each friction_angle_deg=30)|"
  "mc50|(a) mohr_coulomb_bond, phi_b 50 deg|$(each law=mohr_coulomb_bond) $(each friction_angle_deg=50)|"
  "mc50t|(a) phi_b 50 deg, PFC's line (tension lowers tau_c)|$(each law=mohr_coulomb_bond) $(each friction_angle_deg=50) $(each tension_lowers=1)|"
  "g120|(b) interaction range 1.2 (r_a + r_b)|--material-set cohesive_particle.contact_radius_factor=1.2|"
  "g140|(b) interaction range 1.4 (r_a + r_b)|--material-set cohesive_particle.contact_radius_factor=1.4|"
  "l100|(c) R_B = 1.0 min(r_a, r_b)|$(each disc_radius_m=null) $(each radius_multiplier=1.0)|"
  "l070|(c) R_B = 0.7 min(r_a, r_b)|$(each disc_radius_m=null) $(each radius_multiplier=0.7)|"
  "ms691|material_scale k = 6.91 (the loop's fit, paper + limestone, quick)|--material-set effects.material_scale.factor=6.91|"
)
for row in "${rows[@]}"; do
  IFS='|' read -r id label sets check <<<"$row"
  for t in ucs brazilian; do
    d="$out/$id/$t"; [ -f "$d/summary.json" ] && continue
    rm -rf "$d"
    flag="--no-check"; [ "$check" = "check" ] && flag=""
    # shellcheck disable=SC2086
    "$bin" material-test "$here/assets/material_tests/$t.yaml" --out "$d" --quiet $flag $sets
  done
done
python3 - "$out" "${rows[@]}" <<'PY'
import json, sys
out = sys.argv[1]; rows = [r.split('|') for r in sys.argv[2:]]
res = []
md = ["| material | spheres (UCS) | coordination | UCS (MPa) | BTS (MPa) | UCS/BTS | E (GPa) | nu | peak at half speed |",
      "|---|---|---|---|---|---|---|---|---|"]
for rid, label, _, check in rows:
    u = json.load(open(f"{out}/{rid}/ucs/summary.json")); b = json.load(open(f"{out}/{rid}/brazilian/summary.json"))
    ucs = u["macro"]["ucs_pa"] / 1e6; bts = b["macro"]["tensile_strength_pa"] / 1e6
    e = u["macro"]["young_modulus_pa"]; nu = u["macro"]["poisson_ratio"]
    qs = "—"
    if u["quasi_static"].get("peak_change") is not None:
        qs = "UCS %+.1f %%, BTS %+.1f %%" % (100 * (u["quasi_static"]["half_speed_peak_stress_pa"] / u["macro"]["ucs_pa"] - 1),
                                           100 * (b["quasi_static"]["half_speed_peak_stress_pa"] / b["macro"]["tensile_strength_pa"] - 1))
    res.append({"id": rid, "material": label, "ucs_pa": ucs * 1e6, "bts_pa": bts * 1e6, "ratio": ucs / bts, "young_modulus_pa": e,
                "poisson_ratio": nu, "spheres": u["specimen"]["spheres"], "coordination": u["specimen"]["coordination"],
                "bts_peak_is_last_row": b["macro"]["peak_is_last_row"], "ucs_wall_s": u["performance"]["wall_s"]})
    md.append("| %s | %d | %.2f | %.2f | %.2f%s | %.1f | %.2f | %.3f | %s |" % (label, u["specimen"]["spheres"], u["specimen"]["coordination"], ucs, bts,
              " (no drop by max_strain)" if b["macro"]["peak_is_last_row"] else "", ucs / bts, e / 1e9, nu, qs))
md.append("| limestone (tabulated ranges, docs/material_tests.md) | | | 30–250 | UCS / (10–20) | 10–20 | 10–80 | 0.2–0.3 | |")
open(f"{out}/material_table.md", "w").write("\n".join(md) + "\n")
json.dump(res, open(f"{out}/material_table.json", "w"), indent=1)
print("\n".join(md))
PY
