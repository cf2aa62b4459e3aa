#!/usr/bin/env python3
"""Writes three files `drc-console policies import` must refuse (console_e2e_test).

usage: make_bad_modules.py GOOD.pt OUT_DIR

  wrong_shape.pt      a TorchScript module that returns 5 values instead of a chunk
  truncated.pt        the first half of GOOD.pt
  not_torchscript.pt  a plain torch.save of a state dict (pickle, not TorchScript)
  other_arm.pt        a well-formed module and spec (other_arm.pt.json) for 3 image features:
                      it imports, and an arm that provides 20 refuses it
"""
import json
import os
import sys

import torch


class OtherArm(torch.nn.Module):
    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return torch.zeros(1, 16, 7) + observation.sum()


class WrongShape(torch.nn.Module):
    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return observation[:, :5]


def main():
    good, out = sys.argv[1], sys.argv[2]
    torch.jit.script(WrongShape()).save(os.path.join(out, "wrong_shape.pt"))
    with open(good, "rb") as f:
        data = f.read()
    with open(os.path.join(out, "truncated.pt"), "wb") as f:
        f.write(data[: len(data) // 2])
    torch.save(torch.nn.Linear(4, 4).state_dict(), os.path.join(out, "not_torchscript.pt"))
    torch.jit.script(OtherArm()).save(os.path.join(out, "other_arm.pt"))
    with open(good + ".json") as f:
        spec = json.load(f)
    features = 3
    spec["image_feature_count"] = features
    for key in ("observation_min", "observation_max"):
        spec["normalization"][key] = spec["normalization"][key][-(features + 7):]
    with open(os.path.join(out, "other_arm.pt.json"), "w") as f:
        json.dump(spec, f)


if __name__ == "__main__":
    main()
