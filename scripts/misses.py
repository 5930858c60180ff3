#!/usr/bin/env python3
"""Why experiment 3 named the wrong node: each miss of the default variant, sorted by what the scene
held of the true node's own objects (objects whose label no other object of the world has).

Usage: scripts/misses.py WORLD_FILE RUN_DIR [RUN_DIR ...]
  WORLD_FILE  the world the runs were made on (`hybridloc-sim generate ... --out WORLD_FILE`)
  RUN_DIR     a `hybridloc-sim experiments --world WORLD_FILE ... --out RUN_DIR` output (exp3_trials.csv)

Classes, for a miss (the answer did not name the true node, or answered not_localized):
  own object recognized            one of the true node's own objects was recognized
  own objects removed              every own object of the true node was taken out of the scene
  own object present, not seen     an own object was in the scene and not recognized (occluded, far)
  no own object                    the true node has no object of its own (a corridor)
with "(nothing recognized)" added when no object at all was recognized.
"""
import collections
import csv
import sys


def inside(poly, x, y):
    c = False
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < (x2 - x1) * (y - y1) / (y2 - y1) + x1:
            c = not c
    return c


def read_world(path):
    objects, nodes = [], []
    for line in open(path):
        f = line.split('#', 1)[0].split()
        if not f:
            continue
        if f[0] == 'object':
            if 'absent' not in f:  # an object marked absent is in no scene
                objects.append((f[1], float(f[3]), float(f[4])))
        elif f[0] == 'node':
            r = f.index('region') if 'region' in f else None
            v = [float(t) for t in f[r + 1:]] if r is not None else []
            nodes.append((f[1], list(zip(v[0::2], v[1::2]))))
    return objects, nodes


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    objects, nodes = read_world(sys.argv[1])
    count = collections.Counter(label for label, _, _ in objects)
    own = {i: [label for label, x, y in objects if count[label] == 1 and poly and inside(poly, x, y)]
           for i, (_, poly) in enumerate(nodes)}
    for run in sys.argv[2:]:
        rows = [r for r in csv.DictReader(open(run + '/exp3_trials.csv')) if r['variant'] == 'default']
        classes = collections.Counter()
        bare = bare_right = 0  # positions whose true node had every own object removed
        for r in rows:
            t = int(r['true_node'])
            right = t >= 0 and r['answer'] != 'not_localized' and int(r['estimated_node']) == t
            if t >= 0 and own[t] and set(own[t]) <= set(r['removed'].split()):
                bare += 1
                bare_right += 1 if right else 0
            if t < 0 or right:
                continue
            recognized = set(r['recognized'].split())
            removed = set(r['removed'].split())
            mine = own[t]
            if not mine:
                key = 'no own object'
            elif recognized & set(mine):
                key = 'own object recognized'
            elif set(mine) <= removed:
                key = 'own objects removed'
            else:
                key = 'own object present, not seen'
            if not recognized:
                key += ' (nothing recognized)'
            classes[key] += 1
        total = sum(classes.values())
        print(f'{run}: {len(rows)} positions, {total} misses')
        for k, v in classes.most_common():
            print(f'  {v:3d}  {k}')
        print(f'  positions whose true node had every own object removed: {bare}, '
              f'{bare_right} of them still named it')


if __name__ == '__main__':
    main()
