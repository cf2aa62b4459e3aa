#!/usr/bin/env python3
"""Train a small behaviour-cloning policy on a drc export and save it for drc's arms.

The loop in Python, end to end (docs/export.md):

    drc-console episodes export --task harvest --out harvest.hdf5
    python3 examples/python/train_bc.py harvest.hdf5 --out policy.pt
    drc-console policies import policy.pt --spec policy.pt.json
    drc-console policies deploy v7

The policy reads what drc's own policies read: two observation frames (the current one and
the one `history_lag` steps back, clamped at the episode start), each the export's
obs/drc_frame row, mapped to [-1, 1] with per-dimension min-max statistics; it predicts the
next `horizon` executed actions (the export's `actions`, padded with the episode's last),
normalised the same way. The arm undoes the normalisation and runs the chunk through its
usual chunking, DRC and safety limits. Needs python3-h5py, python3-numpy and python3-torch.
"""

import argparse
import json
import sys

import h5py
import numpy as np
import torch

# A dimension whose range is below this is treated as constant (drc's AffineMap does the same,
# so an unseen value is not blown up).
CONSTANT_RANGE = 1e-3


def read_export(path):
    """Returns (task, feature_count, episodes) with episodes a list of (frames, actions)."""
    with h5py.File(path, "r") as f:
        data = f["data"]
        env = json.loads(data.attrs["env_args"])
        tasks = env["env_kwargs"]["tasks"]
        feature_count = int(data.attrs["image_feature_count"])
        episodes = []
        for name in sorted(data.keys(), key=lambda n: int(n.split("_")[1])):
            demo = data[name]
            episodes.append((demo["obs/drc_frame"][()].astype(np.float32),
                             demo["actions"][()].astype(np.float32)))
    return tasks, feature_count, episodes


def affine(values_min, values_max):
    centre = 0.5 * (values_max + values_min)
    half = 0.5 * (values_max - values_min)
    half[half < CONSTANT_RANGE] = 1.0
    return centre, half


def build_samples(episodes, horizon, history, lag):
    observations, chunks = [], []
    for frames, actions in episodes:
        n = len(frames)
        for t in range(n):
            parts = [frames[t]]
            if history == 2:
                parts.append(frames[max(t - lag, 0)])
            observations.append(np.concatenate(parts))
            chunks.append(actions[np.minimum(np.arange(t, t + horizon), n - 1)])
    return np.stack(observations), np.stack(chunks)


class Policy(torch.nn.Module):
    def __init__(self, observation_dim, horizon, action_dim, hidden):
        super().__init__()
        self.horizon = horizon
        self.action_dim = action_dim
        self.net = torch.nn.Sequential(
            torch.nn.Linear(observation_dim, hidden), torch.nn.ReLU(),
            torch.nn.Linear(hidden, hidden), torch.nn.ReLU(),
            torch.nn.Linear(hidden, horizon * action_dim))

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.net(observation).view(-1, self.horizon, self.action_dim)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("export", help="an HDF5 file from drc-console episodes export")
    parser.add_argument("--out", required=True, help="TorchScript file to write (.pt); the "
                        "import spec goes beside it as OUT.json")
    parser.add_argument("--task", help="task the policy is for (default: the export's only task)")
    parser.add_argument("--horizon", type=int, default=16, help="actions per chunk (the arm's)")
    parser.add_argument("--history", type=int, default=2, choices=(1, 2))
    parser.add_argument("--history-lag", type=int, default=8,
                        help="steps between the two frames: the arm's executed sub-chunk")
    parser.add_argument("--epochs", type=int, default=200)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--learning-rate", type=float, default=1e-3)
    parser.add_argument("--hidden", type=int, default=256)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    tasks, feature_count, episodes = read_export(args.export)
    task = args.task or (tasks[0] if len(tasks) == 1 else None)
    if task is None:
        sys.exit(f"the export holds tasks {tasks}; name one with --task")
    if not episodes:
        sys.exit("the export holds no episodes")
    torch.manual_seed(args.seed)
    np.random.seed(args.seed)

    all_frames = np.concatenate([frames for frames, _ in episodes])
    all_actions = np.concatenate([actions for _, actions in episodes])
    observation_min, observation_max = all_frames.min(0), all_frames.max(0)
    action_min, action_max = all_actions.min(0), all_actions.max(0)
    obs_centre, obs_half = affine(observation_min, observation_max)
    act_centre, act_half = affine(action_min, action_max)

    observations, chunks = build_samples(episodes, args.horizon, args.history, args.history_lag)
    observations = (observations - np.tile(obs_centre, args.history)) / np.tile(obs_half,
                                                                                args.history)
    chunks = (chunks - act_centre) / act_half
    x = torch.from_numpy(observations.astype(np.float32))
    y = torch.from_numpy(chunks.astype(np.float32))

    model = Policy(x.shape[1], args.horizon, y.shape[2], args.hidden)
    optimizer = torch.optim.Adam(model.parameters(), lr=args.learning_rate)
    losses = []
    for epoch in range(args.epochs):
        order = torch.randperm(len(x))
        total = 0.0
        for start in range(0, len(x), args.batch_size):
            batch = order[start:start + args.batch_size]
            loss = torch.nn.functional.mse_loss(model(x[batch]), y[batch])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(batch)
        losses.append(total / len(x))
    model.eval()
    torch.jit.script(model).save(args.out)

    spec = {
        "task": task,
        "image_feature_count": feature_count,
        "prediction_horizon": args.horizon,
        "history": args.history,
        "history_lag": args.history_lag,
        "normalization": {
            "observation_min": observation_min.tolist(),
            "observation_max": observation_max.tolist(),
            "action_min": action_min.tolist(),
            "action_max": action_max.tolist(),
        },
        "epochs": args.epochs,
        "seed": args.seed,
        "loss_curve": losses,
    }
    with open(args.out + ".json", "w") as f:
        json.dump(spec, f)
    print(f"trained on {len(episodes)} episodes ({len(x)} samples), final loss {losses[-1]:.4f}; "
          f"wrote {args.out} and {args.out}.json")


if __name__ == "__main__":
    main()
