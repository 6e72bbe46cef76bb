#!/usr/bin/python3
"""Two result files of the same dataset side by side: every frame's shift in units of the first file's sigma
(translation per axis, rotation per axis of the relative rotation vector), every noise group's used value in
units of its estimate's sigma, and the dropped points of each. Used to check that a faster pipeline finds the
answer of the slower one (docs/performance.md).

usage: bench/compare_results.py REFERENCE.yaml OTHER.yaml
"""
import math
import sys

import yaml


def rotvec(q):
    w, x, y, z = q if q[0] >= 0 else [-c for c in q]  # q and -q are the same rotation
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-15:
        return [0.0, 0.0, 0.0]
    angle = 2 * math.atan2(n, w)
    return [angle * c / n for c in (x, y, z)]


def relative(qa, qb):
    # qa^-1 * qb
    w1, x1, y1, z1 = qa[0], -qa[1], -qa[2], -qa[3]
    w2, x2, y2, z2 = qb
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def main():
    a = yaml.load(open(sys.argv[1]), Loader=yaml.CSafeLoader)
    b = yaml.load(open(sys.argv[2]), Loader=yaml.CSafeLoader)
    fb = {f['name']: f for f in b['frames']}
    worst, worst_name, count = 0.0, '', 0
    worst_static, worst_static_name = 0.0, ''
    for f in a['frames']:
        g = fb.get(f['name'])
        if g is None or 'sigma_translation_mm' not in f:
            continue
        count += 1
        dt = [1000 * (y - x) for x, y in zip(f['pose']['translation_m'], g['pose']['translation_m'])]
        dr = [math.degrees(v) for v in rotvec(relative(f['pose']['quaternion_wxyz'], g['pose']['quaternion_wxyz']))]
        # the rotation vector's axes are those of the frame (tangent convention of docs/conventions.md)
        shifts = [abs(d) / s for d, s in zip(dt, f['sigma_translation_mm']) if s > 0]
        shifts += [abs(d) / s for d, s in zip(dr, f['sigma_rotation_deg']) if s > 0]
        if shifts and max(shifts) > worst:
            worst, worst_name = max(shifts), f['name']
        # flange@ID and board/NAME@ID are per snapshot; the rest (cameras, targets, objects) static
        static = not (f['name'].startswith('flange@') or f['name'].startswith('board/'))
        if static and shifts and max(shifts) > worst_static:
            worst_static, worst_static_name = max(shifts), f['name']
    print('frames compared: %d; largest shift %.3g sigma (%s); of the static frames %.3g sigma (%s)' %
          (count, worst, worst_name, worst_static, worst_static_name))
    # A result solved with --noise=declared has no noise section.
    gb = {g['name']: g for g in (b.get('noise') or {}).get('groups', [])}
    for g in (a.get('noise') or {}).get('groups', []):
        h = gb.get(g['name'])
        if h is None:
            print('noise group %s: only in the first' % g['name'])
            continue
        s = g['sigma_of_estimate'] or float('nan')
        print('  %-58s used %.5g -> %.5g (%.2f of its sigma), held %s -> %s' %
              (g['name'], g['used'], h['used'], (h['used'] - g['used']) / s, g['agrees_with_declared'],
               h['agrees_with_declared']))
    key = lambda d: (d['snapshot'], d['camera'], d['target'], d['point'])
    da = set(map(key, a.get('dropped') or []))
    db = set(map(key, b.get('dropped') or []))
    print('dropped: %d and %d, %d in both, %d only in the first, %d only in the second' %
          (len(da), len(db), len(da & db), len(da - db), len(db - da)))
    print('verdict: %s -> %s' % ((a.get('verdict') or {}).get('rating'), (b.get('verdict') or {}).get('rating')))


main()
