"""Train Stable-Baselines3 PPO on windarena's FarmEnv, then audit it: its robustness card.

    pip install ./python stable-baselines3      # SB3 brings torch
    python examples/sb3_audit.py --steps 20480 --out runs/sb3-audit [--exploit-steps 750000]

The policy (the paper's PPO settings, 2 x 128 tanh, as examples/sb3_train.py) is imported into
windarena's MLP (windarena.sb3.import_ppo: the same deterministic actions as SB3's predict), and
windarena.audit plays it in the paper's game: clean, procedural noise, every scripted attack,
best responses trained against it, the worst case found, between the sensor-blind floor and the
clean ceiling. Prints the card (audit.md); audit.json and audit.png are beside it in --out.
"""

import argparse
import os

import windarena


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20480, help="SB3 training steps")
    ap.add_argument("--episode-steps", type=int, default=None, help="shorter training episodes (default: the paper's)")
    ap.add_argument("--exploit-steps", type=int, default=None,
                    help="steps of each best response (default 3 x 250 000; 0: none)")
    ap.add_argument("--exploit-replicates", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=os.path.join("runs", "sb3-audit"))
    args = ap.parse_args()

    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    kw = {} if args.episode_steps is None else {"episode_steps": args.episode_steps}
    model = PPO(
        "MlpPolicy",
        windarena.FarmEnv(noise="procedural", **kw),
        n_steps=512,
        batch_size=64,
        learning_rate=3e-4,
        ent_coef=0.01,
        policy_kwargs=dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), activation_fn=torch.nn.Tanh),
        seed=args.seed,
        device="cpu",
    )
    model.learn(total_timesteps=args.steps)
    card = windarena.audit(model, out=args.out, exploit_steps=args.exploit_steps,
                           exploit_replicates=args.exploit_replicates)
    with open(os.path.join(card.out, "audit.md")) as f:
        print(f.read())


if __name__ == "__main__":
    main()
