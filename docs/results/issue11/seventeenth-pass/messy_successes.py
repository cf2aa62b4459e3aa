#!/usr/bin/env python3
"""Why harvest's intervention rate does not fall (seventeenth pass, measured on stored runs).

For every corrected episode of a harvest run, the same policy's uncorrected episode on the same
scene (the experiment runs both) is replayed through the simulator (drc-sim-replay) and put in
one of three classes: `clean` (success with one grasp and no failure event), `messy-success`
(success only after a torn stem, a released or dropped fruit or a missed grasp), `fail`. Per
method, round and class it prints how many corrected episodes the expert pressed in and their
mean pedal-held steps; then, per round, how many of the evaluation's successes are clean.

  messy_successes.py --replay build/arm_agent/sim/drc-sim-replay RUN-s1 RUN-s2 RUN-s3
"""
import argparse
import collections
import json
import re
import subprocess


def replay(tool, db, label):
    """The episodes labelled `label`: seed -> {success, events, grasps}."""
    out = subprocess.run([tool, '--db', db, '--label', label], capture_output=True, text=True,
                         check=True).stdout
    episodes, current = {}, None
    for line in out.splitlines():
        header = re.match(r'(\S+) seed (\d+) \S+: stored (\S+)', line)
        if header:
            current = {'success': header.group(3) == 'success', 'events': 0, 'grasps': 0}
            episodes[header.group(2)] = current
        elif current is not None:
            current['events'] += any(w in line for w in ('torn off', 'let go', 'dropped'))
            current['grasps'] += 'GRASP' in line
    return episodes


def kind(episode):
    if not episode['success']:
        return 'fail'
    return 'clean' if episode['events'] == 0 and episode['grasps'] == 1 else 'messy-success'


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--replay', required=True)
    parser.add_argument('runs', nargs='+')
    args = parser.parse_args()
    pressed = collections.defaultdict(lambda: [0, 0, 0])  # scenes, pressed, held steps
    clean = collections.defaultdict(lambda: [0, 0, 0])    # episodes, successes, clean
    for run in args.runs:
        db = run + '/drc.db'
        task = json.load(open(run + '/results.json'))['tasks']['harvest']
        rounds = max(row['round'] for row in task['intervention']) + 1
        for k in range(rounds + 1):
            evaluation = replay(args.replay, db, f'harvest-r{k}-eval-raspberry')
            c = clean[(k, 'evaluation')]
            c[0] += len(evaluation)
            c[1] += sum(e['success'] for e in evaluation.values())
            c[2] += sum(kind(e) == 'clean' for e in evaluation.values())
            if k == rounds:
                continue
            alone = replay(args.replay, db, f'harvest-r{k}-uncorrected')
            for row in task['intervention']:
                if row['round'] != k:
                    continue
                for scene, held in row['intervention_steps_by_scene'].items():
                    p = pressed[(row['method'], k, kind(alone[scene]))]
                    p[0] += 1
                    p[1] += held > 0
                    p[2] += held
    print('method round alone-class scenes pressed mean-held-steps')
    for key in sorted(pressed):
        n, p, held = pressed[key]
        print(*key, n, p, f'{held / n:.0f}')
    print('round episodes successes clean-successes')
    for key in sorted(clean):
        print(*key, *clean[key])


if __name__ == '__main__':
    main()
