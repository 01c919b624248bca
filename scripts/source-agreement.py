#!/usr/bin/env python3
"""How well one source's rooms agree, class by class, with what the other sources say.

    scripts/source-agreement.py SOURCE CORPUS_DIR [CORPUS_DIR ...]

For every class that SOURCE places in a room and at least one other observed source places
too, SOURCE's room distribution for the class (its instances' weights summed per room) is
compared with the other sources' distribution for the same class (AI2-THOR, BEHAVIOR and
its scenes, TidyBot, ConceptNet, COCO: everything but SOURCE, the derived `near`, `hop` and
`kin`, and ViComTe, which places nothing):

- agree@1: the share of classes whose first room under SOURCE is the others' first room;
- mass@1: the mean share of the others' weight on SOURCE's first room;
- overlap: the mean of sum_r p_source(r) p_others(r), both distributions normalised;

and, below, how often each room comes first among all the classes SOURCE places.

The corpus validation split cannot judge a source's reading of a class: it splits by
object, so a class's instances, the source's among them, are all on one side. This does,
by the only evidence there is on the same class. Several corpus directories (built from
different mapping files) are scored on the same classes, so their rows compare: the classes
the first one scores. A class another build no longer places (a stricter reading drops its
rows) counts there as knowing nothing, every room equally likely: a reading that keeps
few classes is not rewarded for keeping only the clear ones.
"""
import collections
import json
import sys

OBSERVED = {"ai2thor", "behavior", "behavior_scenes", "tidybot", "conceptnet", "coco"}


def read(corpus, source):
    mine = collections.defaultdict(collections.Counter)
    others = collections.defaultdict(collections.Counter)
    with open(f"{corpus}/instances.jsonl") as f:
        for line in f:
            r = json.loads(line)
            feats = {}
            for t, v in r["features"]:
                feats.setdefault(t, v)
            if "room" not in feats or "class" not in feats:
                continue
            key = (feats["class"], feats["room"])
            if r["source"] == source:
                mine[key[0]][key[1]] += r["weight"]
            elif r["source"] in OBSERVED:
                others[key[0]][key[1]] += r["weight"]
    return mine, others


def score(mine, others, classes, rooms):
    n = agree = mass = overlap = 0.0
    for c in classes:
        o = others[c]
        zo = sum(o.values())
        m = mine.get(c)
        if not m or sum(m.values()) <= 0:
            # Nothing known: each room is first with chance 1 / |rooms|.
            m = {r: 1.0 for r in rooms}
        zm = sum(m.values())
        first = max(m.values())
        tops = [r for r in sorted(m) if m[r] == first]
        n += 1
        best = max(sorted(o), key=lambda r: o[r])
        agree += sum(r == best for r in tops) / len(tops)
        mass += sum(o.get(r, 0.0) for r in tops) / len(tops) / zo
        overlap += sum(m[r] / zm * o.get(r, 0.0) / zo for r in m)
    return int(n), agree / max(n, 1), mass / max(n, 1), overlap / max(n, 1)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    source, corpora = sys.argv[1], sys.argv[2:]
    read_in = [read(c, source) for c in corpora]
    first_mine, first_others = read_in[0]
    classes = sorted(c for c in first_mine if first_others.get(c))
    rooms = sorted({r for m, o in read_in for d in (m, o) for c in d.values() for r in c})
    print(f"| corpus | {source} classes also placed elsewhere | agree@1 | mass@1 | overlap |")
    print("|---|---:|---:|---:|---:|")
    for corpus, (mine, _) in zip(corpora, read_in):
        # The other sources as the first corpus has them: the judge stays the same.
        n, a, m, o = score(mine, first_others, classes, rooms)
        print(f"| {corpus} | {n} | {a:.3f} | {m:.3f} | {o:.3f} |")
    print()
    for corpus, (mine, _) in zip(corpora, read_in):
        firsts = collections.Counter(
            max(sorted(d), key=lambda r: d[r]) for d in mine.values() if sum(d.values()) > 0
        )
        rooms_first = ", ".join(f"{r} {k}" for r, k in firsts.most_common())
        print(f"{corpus}: first room of {sum(firsts.values())} {source} classes: {rooms_first}")


if __name__ == "__main__":
    main()
