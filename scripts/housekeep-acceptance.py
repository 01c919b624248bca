#!/usr/bin/env python3
"""How much each schema room accepts of anything in Housekeep's votes: the divisor of the
reader's `room_baseline` (crates/corpus/src/housekeep.rs).

    scripts/housekeep-acceptance.py [housekeep-votes.csv]

An object's vote at a receptacle is (correct + 0.5 * misplaced) / 10 annotators (the weights
of data/mappings/housekeep.toml); its acceptance in a room is the mean over that room's
receptacles (Housekeep's living room and television room are one schema room), and the
room's acceptance the mean over every object judged there.
"""
import collections
import csv
import sys

ROOMS = {"bathroom": "bathroom", "bedroom": "bedroom", "dining_room": "dining room",
         "garage": "garage", "home_office": "office", "kitchen": "kitchen",
         "living_room": "living room", "television_room": "living room"}

path = sys.argv[1] if len(sys.argv) > 1 else "../shared/data/raw/housekeep/housekeep-votes.csv"
votes = collections.defaultdict(list)
for row in csv.DictReader(open(path)):
    room = ROOMS.get(row["room"])
    try:
        v = (int(row["correct"]) + 0.5 * int(row["misplaced"])) / 10
    except ValueError:
        continue
    if room:
        votes[(row["object"], room)].append(v)
per_room = collections.defaultdict(list)
for (obj, room), vs in votes.items():
    per_room[room].append(sum(vs) / len(vs))
objects = len({obj for obj, _ in votes})
print(f"Housekeep ({objects} objects): each room's mean acceptance")
for room, means in sorted(per_room.items(), key=lambda kv: -sum(kv[1]) / len(kv[1])):
    print(f"{room}: {sum(means) / len(means):.2f}")
