import sys, math
# Reads policy_replay's lines (one file per argument): the mean distance between the policy's
# predicted target and the executed one (3-D, mm), by segment (1 autonomous, 2 held, 3 decaying,
# 4 takeover), and the share of steps where they lie within 5 mm.
NAMES = {1: 'autonomous', 2: 'held', 3: 'decaying', 4: 'takeover'}
for path in sys.argv[1:]:
    by = {}
    for line in open(path):
        r = line.split('\t')
        e = [float(x) for x in r[6:9]]; p = [float(x) for x in r[9:12]]
        by.setdefault(int(r[2]), []).append(math.dist(e, p) * 1000)
    parts = []
    for seg in sorted(by):
        v = by[seg]
        parts.append(f"{NAMES.get(seg, seg)} {len(v)} steps {sum(v) / len(v):5.1f} mm ({sum(x < 5 for x in v) / len(v):.2f} within 5 mm)")
    print(f"{path}: " + "; ".join(parts))
