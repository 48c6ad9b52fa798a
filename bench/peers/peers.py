#!/usr/bin/env python3
"""Inputs for the peers from crushlab's own benchmark cases, and the ratio table (bench/peers/run.sh).

  peers.py lammps PACK OUT.data OFFSET_Z        the unbonded ball as a LIGGGHTS granular data file
  peers.py yade-case RUN_DIR OUT.json           the built cohesive particle of a crushlab run (its
                                                particle_spheres.csv, particle_bonds.csv, scenario.yaml
                                                and summary.json) as the Yade script's case file
  peers.py table RESULTS_DIR                    ratio table: RESULTS_DIR/peers.md and peers.json
"""
import csv, glob, json, math, os, re, sys

import yaml


def lammps(pack, out, offset_z):
    rows = [tuple(map(float, l.split())) for l in open(pack) if l.strip() and not l.startswith('#')]
    with open(out, 'w') as f:
        f.write('crushlab %s: %d spheres, z offset %s m\n\n%d atoms\n2 atom types\n\n' % (pack, len(rows), offset_z, len(rows)))
        f.write('-0.05 0.05 xlo xhi\n-0.05 0.05 ylo yhi\n-0.001 0.06 zlo zhi\n\nAtoms\n\n')
        for i, (x, y, z, r) in enumerate(rows, 1):  # atom-ID atom-type diameter density x y z
            f.write('%d 1 %.17g 2650 %.17g %.17g %.17g\n' % (i, 2 * r, x, y, z + float(offset_z)))
    print('wrote %s: %d spheres' % (out, len(rows)))


def yade_case(run_dir, out):
    sc = yaml.safe_load(open(os.path.join(run_dir, 'scenario.yaml')))
    summary = json.load(open(os.path.join(run_dir, 'summary.json')))
    cp = sc['cohesive_particle']
    mat = sc['materials'][cp['material']]
    g, nu = float(mat['shear_modulus_pa']), float(mat['poisson_ratio'])  # PyYAML reads 6.0e11 as text
    rows = list(csv.DictReader(open(os.path.join(run_dir, 'particle_spheres.csv'))))
    spheres = [{'x': [float(r['x_m']), float(r['y_m']), float(r['z_m'])], 'r': float(r['radius_m'])} for r in rows]
    first = int(rows[0]['sphere'])  # the scenario index of the particle's first sphere
    bonds = []
    for r in csv.DictReader(open(os.path.join(run_dir, 'particle_bonds.csv'))):
        c = {k: float(v) for k, v in sc['bond_classes'][r['class']].items() if k != 'law' and not isinstance(v, bool)}
        rb = c['disc_radius_m']
        area, polar = math.pi * rb * rb, 0.5 * math.pi * rb ** 4
        # Parallel bond (Potyondy & Cundall 2004): k_n = S_n A, k_s = S_t A, bending S_n J/2, twist S_t J;
        # Yade checks force limits only: tension sigma_c A, shear tau_c A (no bending term).
        bonds.append({'a': int(r['sphere_a']) - first, 'b': int(r['sphere_b']) - first,
                      'kn': c['normal_stiffness_n_m3'] * area, 'ks': c['shear_stiffness_n_m3'] * area,
                      'kr': c['normal_stiffness_n_m3'] * 0.5 * polar, 'ktw': c['shear_stiffness_n_m3'] * polar,
                      'fn_max': c['normal_strength_pa'] * area, 'fs_max': c['shear_strength_pa'] * area})
    steel = sc['materials']['steel']
    pair = lambda a, b: next(p for p in sc['pairs'] if sorted(p['materials']) == sorted([a, b]))
    case = {'young_pa': 2 * g * (1 + nu), 'poisson': nu, 'density': summary['particle']['sub_sphere_density_kg_m3'],
            'friction': float(pair(cp['material'], cp['material'])['static_friction']),
            'steel_young_pa': 2 * float(steel['shear_modulus_pa']) * (1 + float(steel['poisson_ratio'])),
            'steel_poisson': float(steel['poisson_ratio']),
            'steel_friction': float(pair(cp['material'], 'steel')['static_friction']),
            'gap_m': float(sc['impact']['gap_m']), 'speed_m_s': summary['particle']['impact_speed_m_s'],
            'step_s': summary['time']['step_s'], 'duration_s': 1e-3, 'spheres': spheres, 'bonds': bonds}
    json.dump(case, open(out, 'w'))
    print('wrote %s: %d spheres, %d bonds, dt %.4g s' % (out, len(spheres), len(bonds), case['step_s']))


def bench_rates(path):
    """particle-steps/s per (benchmark, threads) of a crushlab_bench JSON file (the laws' vector loops,
    as runs use them; the scalar loops' rows, vector_kernels = 0, are left out)."""
    out = {}
    for b in json.load(open(path))['benchmarks']:
        m = re.match(r'BM_(\w+)/(\d+)', b['name'])
        if m and 'particle_steps_per_s' in b and b.get('vector_kernels', 1) != 0:
            out[(m.group(1), int(m.group(2)))] = b['particle_steps_per_s']
    return out


def median(v):
    v = sorted(v)
    return v[len(v) // 2] if v else None


def table(res):
    crush = bench_rates(os.path.join(res, 'crushlab_bench.json'))
    base = bench_rates(os.path.join(res, 'baseline_bench.json')) if os.path.exists(os.path.join(res, 'baseline_bench.json')) else {}
    lig = {}
    for f in glob.glob(os.path.join(res, 'liggghts_np*_r*.log')):
        m = re.search(r'Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms', open(f).read())
        if m:
            lig.setdefault(int(m.group(2)), []).append(int(m.group(4)) * int(m.group(3)) / float(m.group(1)))
    yade = {}
    for f in glob.glob(os.path.join(res, 'yade_j*_r*.json')):
        r = json.load(open(f))
        yade.setdefault(r['threads'], []).append(r['particle_steps_per_s'])
    rows = []
    for case, peer, rates in (('UnbondedBallImpact', 'LIGGGHTS 3.8.0', lig), ('CohesiveImpactToSettled', 'Yade 2023.02a', yade)):
        for t in (1, 2):
            c, p, b = crush.get((case, t)), median(rates.get(t, [])), base.get((case, t))
            rows.append({'case': case, 'threads': t, 'crushlab_particle_steps_per_s': c, 'peer': peer,
                         'peer_particle_steps_per_s': p, 'ratio_to_peer': c / p if c and p else None,
                         'baseline_particle_steps_per_s': b, 'ratio_to_baseline': c / b if c and b else None})
    versions = open(os.path.join(res, 'versions.txt')).read() if os.path.exists(os.path.join(res, 'versions.txt')) else ''
    json.dump({'versions': versions, 'rows': rows}, open(os.path.join(res, 'peers.json'), 'w'), indent=1)
    fmt = lambda v, f: (f % v) if v else 'n/a'
    md = ['```', versions.strip(), '```', '',
          '| case | threads / ranks | crushlab (M particle-steps/s) | peer | peer (M) | crushlab / peer | before (M) | now / before |',
          '|---|---|---|---|---|---|---|---|']
    for r in rows:
        md.append('| %s | %d | %s | %s | %s | %s | %s | %s |' % (
            r['case'], r['threads'], fmt(r['crushlab_particle_steps_per_s'] and r['crushlab_particle_steps_per_s'] / 1e6, '%.2f'),
            r['peer'], fmt(r['peer_particle_steps_per_s'] and r['peer_particle_steps_per_s'] / 1e6, '%.2f'),
            fmt(r['ratio_to_peer'], '%.2fx'), fmt(r['baseline_particle_steps_per_s'] and r['baseline_particle_steps_per_s'] / 1e6, '%.2f'),
            fmt(r['ratio_to_baseline'], '%.2fx')))
    open(os.path.join(res, 'peers.md'), 'w').write('\n'.join(md) + '\n')
    print('\n'.join(md))


if __name__ == '__main__':
    cmd = sys.argv[1] if len(sys.argv) > 1 else ''
    if cmd == 'lammps' and len(sys.argv) == 5:
        lammps(*sys.argv[2:])
    elif cmd == 'yade-case' and len(sys.argv) == 4:
        yade_case(*sys.argv[2:])
    elif cmd == 'table' and len(sys.argv) == 3:
        table(sys.argv[2])
    else:
        sys.exit(__doc__)
