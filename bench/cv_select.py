#!/usr/bin/env python3
"""Leave-half-out cross-validation of a parameter choice over eval runs.

  cv_select.py METHOD NAME=run.json [NAME=run.json ...] [-synthetic]

Each run.json is `pcl_live_cluster_eval mosd ... -json` of one setting. The
scenes are split by the parity of their number (even / odd); the setting with
the best mean ARI of METHOD on one half is scored on the other half, both ways.
Prints per setting the mean ARI over all scenes and per category, then the
cross-validated ARI per category (each scene scored by the setting chosen on
the half it is not in). Synthetic scenes (category 'syn ...') are reported
apart and never used for the choice unless -synthetic is given.
"""
import json, re, sys
from collections import defaultdict

args = sys.argv[1:]
use_syn = '-synthetic' in args
args = [a for a in args if a != '-synthetic']
method, runs = args[0], {}
for a in args[1:]:
    name, path = a.split('=', 1)
    runs[name] = {s['scene']: s for s in json.load(open(path))['scenes']}
names = list(runs)
scenes = list(runs[names[0]])
def idx(s):
    m = re.search(r'(\d+)$', s)
    return int(m.group(1)) if m else 0
def cat(s):
    return runs[names[0]][s]['category']
def mean(xs):
    return sum(xs) / len(xs) if xs else float('nan')
real = [s for s in scenes if not runs[names[0]][s].get('synthetic', False)]
syn = [s for s in scenes if runs[names[0]][s].get('synthetic', False)]
cats = sorted({cat(s) for s in real}) + ['mean'] + sorted({cat(s) for s in syn}) + (['syn mean'] if syn else [])
def members(c):
    if c == 'mean': return real
    if c == 'syn mean': return syn
    return [s for s in scenes if cat(s) == c]
print('%-28s' % 'setting' + ''.join(' %14s' % c[:14] for c in cats))
for n in names:
    print('%-28s' % n + ''.join(' %14.3f' % mean([runs[n][s][method]['ari'] for s in members(c)]) for c in cats))
pool = real + (syn if use_syn else [])
halves = [[s for s in pool if idx(s) % 2 == 0], [s for s in pool if idx(s) % 2 == 1]]
pick = {}
for h in (0, 1):
    best = max(names, key=lambda n: (mean([runs[n][s][method]['ari'] for s in halves[h]]), -names.index(n)))
    print('chosen on the %s half: %s (%.3f there, %.3f on the other half)' % (
        'even' if h == 0 else 'odd', best, mean([runs[best][s][method]['ari'] for s in halves[h]]),
        mean([runs[best][s][method]['ari'] for s in halves[1 - h]])))
    for s in scenes:
        if idx(s) % 2 != h:
            pick.setdefault(s, best)
print('%-28s' % 'cross-validated' + ''.join(
    ' %14.3f' % mean([runs[pick[s]][s][method]['ari'] for s in members(c)]) for c in cats))
