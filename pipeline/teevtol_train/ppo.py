"""PPO for teevtol (paper §III-A), CleanRL-shaped: Args → make_env → Agent → rollout → GAE → update → log.

The environment is the Rust one (``teevtol`` bindings, a batched env stepping
in Rust); nothing about the physics, rewards, curriculum or shaping is in
this file. What is here is the learning algorithm and the paper's tweaks:
tanh MLPs with LayerNorm, BatchNorm and Dropout, observation normalisation
exported inside the ONNX graph, linear learning-rate decay, reward scaling by
the running std of the discounted return, GAE, separate actor/critic Adam.

Variants (paper's training figure): ``--variant ours`` (everything),
``nostage`` (ours without the curriculum), ``vanilla`` (plain PPO: no
LN/BN/Dropout, no reward scaling, no curriculum).

Deviations from the paper's hyperparameter table, and why:

* rollout: the paper's buffer of 4096 transitions from one env becomes
  ``num_envs × num_steps`` (1024 × 16 = 16384) because the Rust env is batched.
* minibatch: 4096 instead of 256. On this CPU a PPO minibatch costs
  35 µs/sample at 256 rows and 8.5 µs/sample at 4096 (measured, 1 thread);
  the update dominates the wall time (the Rust env steps 1024 envs in
  ~0.2 ms), so the larger minibatch is what makes a 10-minute budget learn.
* learning rates: actor 1e-3 and critic 1e-3 instead of the paper's 1e-4 /
  3e-4. With the paper's rates the smoke world (24×16×6 synthetic city) was
  at 1.5 % success after 1.2 M steps (60 s); with 5e-4 / 1e-3 at 15 %; with
  1e-3 / 1e-3 at 59 % after 0.5 M steps and promoted to the mid stage
  (measured, same seed). A 10-minute budget per policy on 2 shared cores
  leaves no room for the paper's slower rates; the linear decay to 0 still
  applies.
* progress weight α3: −0.5 per metre instead of the paper's −0.04. With
  10 m cells a move costs ≈ 3.5 × 1.1 kJ ≈ 3.9 reward while a cell of
  progress paid only 0.4, so on the real city grid the policy learned to
  crash at once (−100) rather than fly (measured: 0.5 % success, 3.5 steps
  per episode after 2.5 M steps). The distance term is a telescoping sum,
  Σ α3·ΔD = α3·(D_end − D_start), i.e. potential-based shaping: for
  episodes that reach the goal it adds the same amount whatever the path,
  so a larger weight makes progress visible without changing which
  successful path is best (up to the γ < 1 discount). The env's α1, α2,
  terminal rewards and shaping are the paper's.
* Adam ε: the paper's table says 0.2, which is the clip coefficient's value;
  we read it as a transcription slip and use ε = 1e-5 (CleanRL's), keeping
  clip = 0.2.
* BatchNorm/Dropout in PPO: rollouts and export use eval mode (running BN
  statistics, no dropout); the update uses train mode. The small mismatch
  between behaviour and update log-probs is absorbed by the clip; dropout is
  kept small (0.02) for that reason.

Beyond the paper (``--expert DEMOS.npz``, used by ``make train`` for
``energy``): the actor is first cloned from Dijkstra demonstrations
(teevtol_train.expert) and refined by DAgger rounds, then PPO runs with a
cloning term added to each minibatch (DAPG, Rajeswaran et al. 2018) and the
observation statistics frozen at the demonstrations'. Pure PPO's energy
policy flew near the time-optimal route in strong wind (measured 11-13 %
above Dijkstra-energy on the training fields), because the energy optimum
dives into the street canyons at ground level, a detour its exploration did
not find.

Issue 10's recipe (``make train``; ``train_shipped --recipe fresh``):
``--mask-actions`` (MaskablePPO: illegal moves get logit -1e8 in sampling,
log-prob, entropy, cloning and greedy evaluation; the mask comes from the
scene through ``env.action_masks()``), ``--rel-features`` (dest - cell, its
length and direction as the first layer, inside the exported graph),
``--fresh-pairs-per-class`` (the env's pools are fresh random pairs over the
flight band, never a population pair nor OD1-3) and
``--expert-dests-per-field`` (the warm start flies the Dijkstra expert over
fresh pairs from label tables, then DAgger; see teevtol_train.expert).
Layout: this file is Args + the PPO loop; cloning.py the warm start,
checkpoint.py / runlog.py what a run leaves behind, export.py the ONNX file.

    python -m teevtol_train.ppo --strategy energy --winds a.h5 b.h5 --od od.json --out runs/energy
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import random
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn, optim

from .agent import Agent, RewardScaler, RunningMeanStd, greedy_actions
from .checkpoint import export_metadata, make_agent, save_checkpoint
from . import expert as demos
from .cloning import as_demos, bc_loss, behaviour_clone, load_expert
from .envs import EvalSet, TrainEnv
from .export import export_agent
from .runlog import EVAL_FIELDS, PROGRESS_FIELDS, CsvLog, drop_rows_after


@dataclass
class Args:
    exp_name: str = "teevtol"
    """name written into the logs and the ONNX metadata"""
    variant: str = "ours"
    """ours | nostage | vanilla (see the module docstring)"""
    strategy: str = "energy"
    """reward strategy of the env: energy | time | all"""
    winds: list[str] = field(default_factory=list)
    """training wind assets (.h5); one scene each, episodes spread over them"""
    eval_winds: list[str] = field(default_factory=list)
    """held-out wind assets evaluated (not trained on) during training"""
    allow_unconverged: bool = False
    """train on wind assets marked converged = false (refused otherwise, as by teevtol eval)"""
    wind_scales: list[float] = field(default_factory=list)
    """wind-speed randomisation: the training world holds every training asset once per factor, its
    wind and gust sigma times the factor (empty: each asset once, as it is); the expert warm start
    covers the scaled fields too"""
    synthetic: str = ""
    """"NX,NY,NZ": train on a seeded synthetic world instead of --winds (smoke tests only)"""
    od: str = "assets/od/helsinki.json"
    """OD set (pools for the curriculum + the evaluation pairs)"""
    config: str = ""
    """optional flight config (TOML/JSON) passed to the env; empty: defaults"""
    out: str = "runs/teevtol"
    """output folder: progress.csv, eval.csv, checkpoint.pt, policy.onnx, args.json"""
    seed: int = 1
    """seed of torch, numpy and the env"""
    threads: int = 1
    """torch CPU threads. 1, not 2: on the shared 2-core machine, 2 OpenMP threads made a 1024-row
    forward pass 70x slower (256 ms vs 3.8 ms, measured) because the second thread spins against
    the Rust env's and other jobs' threads"""
    num_envs: int = 1024
    """parallel episodes in the Rust batched env"""
    num_steps: int = 16
    """steps per env per rollout (rollout = num_envs × num_steps)"""
    total_timesteps: int = 50_000_000
    """stop after this many env steps ..."""
    time_budget_s: float = 900.0
    """... or after this many seconds of training, whichever comes first"""
    actor_lr: float = 1e-3
    """actor Adam learning rate (paper: 1e-4; see the module docstring)"""
    critic_lr: float = 1e-3
    """critic Adam learning rate (paper: 3e-4; see the module docstring)"""
    anneal_lr: bool = True
    """linear decay of both learning rates to 0 over the step/time budget"""
    adam_eps: float = 1e-5
    """Adam ε (see the module docstring for the paper's 0.2)"""
    gamma: float = 0.99
    """discount"""
    gae_lambda: float = 0.95
    """GAE λ"""
    num_minibatches: int = 4
    """minibatches per epoch (4 x 4096; see the module docstring for the paper's 256)"""
    update_epochs: int = 4
    """epochs over each rollout"""
    norm_adv: bool = True
    """normalise advantages per minibatch"""
    clip_coef: float = 0.2
    """PPO clip"""
    clip_vloss: bool = False
    """clipped value loss (off: plain MSE, more stable with reward scaling)"""
    ent_coef: float = 0.01
    """entropy bonus"""
    vf_coef: float = 0.5
    """value loss weight (separate optimisers, so this only scales the critic's gradient)"""
    max_grad_norm: float = 0.5
    """gradient clipping per network"""
    hidden: int = 64
    """hidden width of actor and critic"""
    layer_norm: bool = True
    """LayerNorm in both MLPs"""
    batch_norm: bool = True
    """BatchNorm in both MLPs"""
    dropout: float = 0.02
    """Dropout probability in both MLPs"""
    reward_scaling: bool = True
    """divide rewards by the running std of the discounted return"""
    alpha_distance: float = -0.5
    """reward per metre of change in distance to the goal (paper: -0.04; see the module docstring)"""
    curriculum: bool = True
    """stage training near → mid → far (env-side); off: all stages mixed"""
    eval_pair_fraction: float = 0.25
    """fraction of envs whose episodes are the evaluation OD pairs (the paper trains on its 3 ODs)"""
    eval_every_s: float = 60.0
    """greedy evaluation on the evaluation pairs every so many seconds"""
    checkpoint_every_s: float = 120.0
    """checkpoint (model, optimisers, statistics) every so many seconds"""
    resume: bool = True
    """continue from out/checkpoint.pt when it exists"""
    init_from: str = ""
    """warm start: take the weights and observation statistics of this checkpoint (a new run otherwise)"""
    progress: bool = True
    """tqdm progress bar"""
    expert: str = ""
    """demonstrations (.npz from teevtol_train.expert): behaviour cloning before PPO, then the DAPG term"""
    bc_epochs: int = 20
    """behaviour-cloning epochs over the demonstrations before the first rollout"""
    bc_coef: float = 0.5
    """weight of the cloning loss added to each PPO minibatch"""
    bc_until: float = 1.0
    """fraction of the budget over which the cloning weight decays linearly to 0 (DAPG); 0: constant"""
    bc_temperature: float = 0.0
    """> 0: with the expert warm start (expert_dests_per_field), cloning and the DAPG term fit soft labels
    softmax(-regret / T) over the moves (regret: how much worse each move is than the expert's under its
    objective, in units of the cheapest legal move from the state; expert.regret_labels) instead of
    the expert's single action"""
    dagger_rounds: int = 0
    """after cloning: rounds of DAgger (fly the cloned policy, label its states with the expert, refit)"""
    dagger_pairs_per_field: int = 200
    """training OD pairs flown per field in each DAgger round"""
    dagger_sample: bool = False
    """DAgger rounds fly the cloned policy by sampling its softmax, not its argmax, so the states beside its
    greedy route (where an unseen wind field pushes it) get expert labels too"""
    critic_warmup_iters: int = 10
    """after cloning: iterations that train only the critic, so the first policy updates see sane advantages"""
    mask_actions: bool = False
    """invalid-action masking (MaskablePPO): illegal moves get logit -1e8 in sampling, log-prob, entropy,
    cloning and evaluation; the mask comes from the scene (env.action_masks())"""
    rel_features: bool = False
    """dest - cell, its length and direction computed in the first layer (inside the exported graph)"""
    obs_version: int = 1
    """observation layout (flight::obs): 1, DESIGN.md's 22 entries; 2, + each move's energy and legality
    and the previous move (79 entries; with rel_features also each move's progress and energy above
    the cheapest move in the first layer); 3, + each move's mean energy over 2, 4 and 8 repeats and how
    many of 8 are possible (187 entries); 4, + each horizontal move's mean energy over 16 repeats at each of
    the lowest 10 layers of the current column and how many are possible (347 entries)"""
    no_reversal: bool = False
    """the actor never undoes its previous move: that move's logit is lowered by 1e4 inside the network
    (agent.NoReversal; in training, every rollout and the exported graph; needs obs_version >= 2)"""
    fresh_pairs_per_class: int = 0
    """> 0: the env's OD pools are this many fresh random pairs per distance class over all free cells of
    the flight band (never a population pair nor OD1-3), plus the city's pools; no stage training"""
    expert_dests_per_field: int = 0
    """> 0: the warm start flies the strategy's Dijkstra expert (teevtol_train.expert.fly) on fresh pairs,
    this many destinations per field (one reverse Dijkstra each) ..."""
    expert_pairs_per_dest: int = 6
    """... with this many origins each (spread over near / mid / far); DAgger flies the same pairs"""
    expert_detour_prob: float = 0.1
    """probability per step of a random legal move while the expert flies (DART noise)"""
    budget_includes_warm_start: bool = False
    """time_budget_s counts the expert warm start too (the run's whole wall time), not only PPO"""
    warm_start_frac: float = 0.75
    """with budget_includes_warm_start: cloning and DAgger stop once this fraction of the budget is spent"""

    def apply_variant(self) -> "Args":
        if self.variant == "nostage":
            self.curriculum = False
        elif self.variant == "vanilla":
            self.layer_norm = self.batch_norm = False
            self.dropout = 0.0
            self.reward_scaling = False
            self.curriculum = False
        elif self.variant != "ours":
            raise SystemExit(f"--variant: expected ours | nostage | vanilla, found {self.variant!r}")
        if self.no_reversal and self.obs_version < 2:
            raise SystemExit(f"{self.strategy}: --no-reversal needs the previous move in the observation "
                             f"(--obs-version 2 or later), found --obs-version {self.obs_version}")
        return self


def strict_bool(text: str) -> bool:
    """``true/false``, ``yes/no``, ``on/off``, ``1/0``; anything else is a usage error (a typo must not read as False)."""
    t = text.strip().lower()
    if t in ("1", "true", "yes", "on"):
        return True
    if t in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, found {text!r}")


def parse_args(argv: list[str] | None = None) -> Args:
    """Every ``Args`` field as ``--kebab-case`` (help from the field's docstring in the source).

    Bools take ``--flag`` (true), ``--flag false`` or ``--no-flag``; lists take ``nargs="*"``.
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    docs = _field_docs()
    for f in dataclasses.fields(Args):
        name = "--" + f.name.replace("_", "-")
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        help_ = f"{docs.get(f.name, '')} (default: {default})"
        if isinstance(default, bool):
            g = p.add_mutually_exclusive_group()
            g.add_argument(name, type=strict_bool, nargs="?", const=True, default=default, metavar="BOOL", help=help_,
                           dest=f.name)
            g.add_argument("--no-" + f.name.replace("_", "-"), action="store_false", dest=f.name,
                           help=argparse.SUPPRESS)
        elif isinstance(default, list):
            item = float if str(f.type) == "list[float]" else str
            p.add_argument(name, nargs="*", type=item, default=default, help=help_)
        else:
            p.add_argument(name, type=type(default), default=default, help=help_)
    return Args(**vars(p.parse_args(argv))).apply_variant()


def _field_docs() -> dict[str, str]:
    """The string under each ``Args`` field (the attribute docstrings, as tyro reads them)."""
    import ast
    import inspect

    body = ast.parse(inspect.getsource(Args)).body[0].body
    docs = {}
    for prev, node in zip(body, body[1:]):
        if isinstance(prev, ast.AnnAssign) and isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            docs[prev.target.id] = " ".join(str(node.value.value).split()).replace("%", "%%")
    return docs


# --------------------------------------------------------------- evaluation --


def evaluate(agent: Agent, evalset: EvalSet, masked: bool) -> list[dict]:
    """Greedy rollout of every (field, OD) evaluation episode as one batch (masked when trained so)."""
    agent.eval()
    return evalset.rollout(lambda obs, mask: greedy_actions(agent, obs, mask if masked else None))


def gap_summary(rows: list[dict]) -> tuple[float, float]:
    """(success rate, mean gap % over successful episodes; NaN if none)."""
    if not rows:
        return float("nan"), float("nan")
    succ = [r for r in rows if r["success"]]
    gaps = [r["gap_pct"] for r in succ if np.isfinite(r["gap_pct"])]
    return len(succ) / len(rows), (float(np.mean(gaps)) if gaps else float("nan"))


# --------------------------------------------------------------------- main --


def train(args: Args) -> Path:
    t_begin = time.time()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "args.json").write_text(json.dumps(dataclasses.asdict(args), indent=2))
    torch.set_num_threads(args.threads)
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)

    env = TrainEnv(args)
    evalset = EvalSet(args)
    obs_dim, n_actions = env.obs_dim, env.n_actions
    agent = make_agent(args, obs_dim, n_actions)
    actor_opt = optim.Adam(agent.actor.parameters(), lr=args.actor_lr, eps=args.adam_eps)
    critic_opt = optim.Adam(agent.critic.parameters(), lr=args.critic_lr, eps=args.adam_eps)
    feat_dim = agent.obs_norm.mean.shape[0]
    obs_rms = RunningMeanStd((feat_dim,))
    scaler = RewardScaler(args.num_envs, args.gamma) if args.reward_scaling else None

    batch_size = args.num_envs * args.num_steps
    minibatch_size = batch_size // args.num_minibatches
    global_step, iteration, elapsed_before = 0, 0, 0.0
    ckpt_path = out / "checkpoint.pt"
    if args.resume and ckpt_path.exists():
        ck = torch.load(ckpt_path, map_location="cpu", weights_only=False)
        agent.load_state_dict(ck["agent"])
        actor_opt.load_state_dict(ck["actor_opt"])
        critic_opt.load_state_dict(ck["critic_opt"])
        obs_rms.load_state_dict(ck["obs_rms"])
        if scaler is not None and ck.get("scaler"):
            scaler.load_state_dict(ck["scaler"])
        global_step, iteration, elapsed_before = ck["global_step"], ck["iteration"], ck["elapsed_s"]
        env.set_stage(ck.get("stage", 0))
        torch.set_rng_state(ck["torch_rng"])
        print(f"resumed from {ckpt_path} at step {global_step} (the env restarts its episodes)")
        # Rows logged after the checkpoint belong to iterations that will run again.
        for log in ("progress.csv", "eval.csv"):
            drop_rows_after(out / log, global_step)
    elif args.init_from:
        ck = torch.load(args.init_from, map_location="cpu", weights_only=False)
        agent.load_state_dict(ck["agent"])
        obs_rms.load_state_dict(ck["obs_rms"])
        print(f"warm start from {args.init_from} (trained {ck['global_step']} steps)")
    expert = None
    if args.expert or args.expert_dests_per_field > 0:
        # The demonstrations aggregated by DAgger are kept beside the run, so a
        # resumed run's cloning term sees the same data.
        aggregated = out / "demonstrations.npz"
        if aggregated.exists() and global_step > 0:
            expert = load_expert(str(aggregated))
        else:
            expert, dagger, stats = warm_start_data(args, env, out)
        if global_step == 0 and not args.init_from:
            obs_rms.update(agent.featurize(expert[0].numpy()))
            agent.obs_norm.set_stats(obs_rms)
            deadline = t_begin + args.warm_start_frac * args.time_budget_s if args.budget_includes_warm_start else None
            expert = behaviour_clone(agent, expert, args, out, dagger, deadline)
            demos.save({"obs": expert[0].numpy(), "action": expert[1].numpy(), "mask": expert[2].numpy(),
                        "regrets": expert[3].numpy() if expert[3].shape[1] else None, "stats": stats}, aggregated)
            # The cloned policy before any PPO update, to measure what PPO adds.
            export_agent(agent, out / "policy_bc.onnx", export_metadata(args, 0))
    progress_log = CsvLog(out / "progress.csv", PROGRESS_FIELDS)
    eval_log = CsvLog(out / "eval.csv", EVAL_FIELDS)

    # Rollout storage (CleanRL layout: [num_steps, num_envs, ...]).
    obs_buf = torch.zeros((args.num_steps, args.num_envs, obs_dim))
    masks_buf = torch.ones((args.num_steps, args.num_envs, n_actions), dtype=torch.bool)
    actions_buf = torch.zeros((args.num_steps, args.num_envs), dtype=torch.long)
    logprobs_buf = torch.zeros((args.num_steps, args.num_envs))
    rewards_buf = torch.zeros((args.num_steps, args.num_envs))
    dones_buf = torch.zeros((args.num_steps, args.num_envs))
    values_buf = torch.zeros((args.num_steps, args.num_envs))

    next_obs_np = env.reset(args.seed + iteration)
    if obs_rms.count < 1:
        obs_rms.update(agent.featurize(next_obs_np))
    agent.obs_norm.set_stats(obs_rms)
    next_obs = torch.as_tensor(next_obs_np)
    next_done = torch.zeros(args.num_envs)

    warm_s = time.time() - t_begin
    start = time.time() - elapsed_before - (warm_s if args.budget_includes_warm_start and global_step == 0 else 0.0)
    print(f"set-up and warm start {warm_s:.0f} s", flush=True)
    last_eval, last_ckpt = -1e9, time.time()
    bar = None
    if args.progress:
        from tqdm import tqdm

        bar = tqdm(total=int(args.time_budget_s), unit="s", desc=f"{args.strategy}/{args.variant}", leave=True)
        bar.update(int(elapsed_before))

    def progress_frac() -> float:
        return max(global_step / args.total_timesteps, (time.time() - start) / args.time_budget_s)

    while progress_frac() < 1.0:
        iteration += 1
        it_start = time.time()
        if args.anneal_lr:
            frac = max(1.0 - progress_frac(), 0.0)
            actor_opt.param_groups[0]["lr"] = frac * args.actor_lr
            critic_opt.param_groups[0]["lr"] = frac * args.critic_lr

        # ---- rollout (statistics frozen so behaviour and update see the same normaliser)
        agent.eval()
        ep_returns, ep_success, ep_remaining = [], [], []
        t_env = t_infer = 0.0
        for step in range(args.num_steps):
            global_step += args.num_envs
            obs_buf[step] = next_obs
            dones_buf[step] = next_done
            t0 = time.time()
            mask = torch.as_tensor(env.action_masks()) if args.mask_actions else None
            if mask is not None:
                masks_buf[step] = mask
            t1 = time.time()
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs, mask=mask)
            values_buf[step] = value.flatten()
            actions_buf[step] = action
            logprobs_buf[step] = logprob
            t2 = time.time()
            next_obs_np, reward, terminated, truncated, finished = env.step(action.numpy())
            t_env += time.time() - t2 + (t1 - t0)
            t_infer += t2 - t1
            done = np.logical_or(terminated, truncated)
            if scaler is not None:
                reward = scaler(reward, done)
            # A truncated episode (step limit) is not a terminal state of the
            # MDP; bootstrapping from its final observation would need a value
            # call per truncation. Treating it as done is CleanRL's choice too.
            rewards_buf[step] = torch.as_tensor(reward, dtype=torch.float32)
            next_obs = torch.as_tensor(next_obs_np)
            next_done = torch.as_tensor(done, dtype=torch.float32)
            for ep in finished:
                ep_returns.append(ep["return"])
                ep_success.append(ep["success"])
                ep_remaining.append(ep["remaining_frac"])

        # ---- GAE
        with torch.no_grad():
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards_buf)
            lastgaelam = 0
            for t in reversed(range(args.num_steps)):
                if t == args.num_steps - 1:
                    nextnonterminal = 1.0 - next_done
                    nextvalues = next_value
                else:
                    nextnonterminal = 1.0 - dones_buf[t + 1]
                    nextvalues = values_buf[t + 1]
                delta = rewards_buf[t] + args.gamma * nextvalues * nextnonterminal - values_buf[t]
                advantages[t] = lastgaelam = delta + args.gamma * args.gae_lambda * nextnonterminal * lastgaelam
            returns = advantages + values_buf

        # ---- update
        t_update = time.time()
        b_obs = obs_buf.reshape((-1, obs_dim))
        b_masks = masks_buf.reshape((-1, n_actions)) if args.mask_actions else None
        b_logprobs = logprobs_buf.reshape(-1)
        b_actions = actions_buf.reshape(-1)
        b_advantages = advantages.reshape(-1)
        b_returns = returns.reshape(-1)
        b_values = values_buf.reshape(-1)
        agent.train()
        clipfracs = []
        b_inds = np.arange(batch_size)
        for _epoch in range(args.update_epochs):
            np.random.shuffle(b_inds)
            for s in range(0, batch_size, minibatch_size):
                mb_inds = b_inds[s : s + minibatch_size]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(
                    b_obs[mb_inds], b_actions[mb_inds], None if b_masks is None else b_masks[mb_inds])
                logratio = newlogprob - b_logprobs[mb_inds]
                ratio = logratio.exp()
                with torch.no_grad():
                    approx_kl = ((ratio - 1) - logratio).mean()
                    clipfracs.append(((ratio - 1.0).abs() > args.clip_coef).float().mean().item())
                mb_adv = b_advantages[mb_inds]
                if args.norm_adv:
                    mb_adv = (mb_adv - mb_adv.mean()) / (mb_adv.std() + 1e-8)
                pg_loss = torch.max(
                    -mb_adv * ratio, -mb_adv * torch.clamp(ratio, 1 - args.clip_coef, 1 + args.clip_coef)
                ).mean()
                newvalue = newvalue.view(-1)
                if args.clip_vloss:
                    v_clipped = b_values[mb_inds] + torch.clamp(
                        newvalue - b_values[mb_inds], -args.clip_coef, args.clip_coef
                    )
                    v_loss = 0.5 * torch.max(
                        (newvalue - b_returns[mb_inds]) ** 2, (v_clipped - b_returns[mb_inds]) ** 2
                    ).mean()
                else:
                    v_loss = 0.5 * ((newvalue - b_returns[mb_inds]) ** 2).mean()
                entropy_loss = entropy.mean()
                loss = pg_loss - args.ent_coef * entropy_loss + v_loss * args.vf_coef
                if expert is not None and args.bc_coef > 0:
                    e_inds = torch.randint(0, expert[1].shape[0], (minibatch_size // 4,))
                    decay = max(1.0 - progress_frac() / args.bc_until, 0.0) if args.bc_until > 0 else 1.0
                    loss = loss + args.bc_coef * decay * bc_loss(agent, expert, e_inds, args.mask_actions,
                                                                 args.bc_temperature)
                actor_opt.zero_grad()
                critic_opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.actor.parameters(), args.max_grad_norm)
                nn.utils.clip_grad_norm_(agent.critic.parameters(), args.max_grad_norm)
                if expert is None or iteration > args.critic_warmup_iters:
                    actor_opt.step()
                critic_opt.step()

        # Observation statistics move only between iterations, and not at all
        # after cloning: the cloned actor's inputs would shift under it
        # (measured: success on the training pairs fell from 12/18 to 2/18
        # after one rollout's update of the statistics).
        if expert is None:
            obs_rms.update(agent.featurize(b_obs.numpy()))
            agent.obs_norm.set_stats(obs_rms)
        t_update = time.time() - t_update

        # ---- log
        now = time.time()
        elapsed = now - start
        sps = batch_size / max(now - it_start, 1e-9)
        progress_log.row(
            iteration=iteration,
            global_step=global_step,
            elapsed_s=elapsed,
            episodes=len(ep_returns),
            episode_return=float(np.mean(ep_returns)) if ep_returns else float("nan"),
            success_rate=float(np.mean(ep_success)) if ep_success else float("nan"),
            remaining_frac=float(np.mean(ep_remaining)) if ep_remaining else float("nan"),
            stage=env.stage(),
            lr_actor=actor_opt.param_groups[0]["lr"],
            pg_loss=pg_loss.item(),
            v_loss=v_loss.item(),
            entropy=entropy_loss.item(),
            approx_kl=approx_kl.item(),
            clipfrac=float(np.mean(clipfracs)),
            steps_per_s=sps,
            env_s=t_env,
            inference_s=t_infer,
            update_s=t_update,
        )
        if now - last_eval >= args.eval_every_s or progress_frac() >= 1.0:
            last_eval = now
            rows = evaluate(agent, evalset, args.mask_actions)
            for r in rows:
                eval_log.row(iteration=iteration, global_step=global_step, elapsed_s=elapsed, **r)
            for split in ("train", "heldout"):
                sub = [r for r in rows if r["split"] == split]
                if sub and bar is not None:
                    s, g = gap_summary(sub)
                    bar.set_postfix_str(f"{split} succ {s:.0%} gap {g:.1f}%", refresh=False)
        if now - last_ckpt >= args.checkpoint_every_s or progress_frac() >= 1.0:
            last_ckpt = now
            save_checkpoint(ckpt_path, args, agent, actor_opt, critic_opt, obs_rms, scaler, global_step,
                            iteration, elapsed, env.stage(), obs_dim, n_actions)
        if bar is not None:
            bar.update(max(int(elapsed) - bar.n, 0))

    if bar is not None:
        bar.close()
    onnx_path = export_agent(agent, out / "policy.onnx", export_metadata(args, global_step))
    print(f"wrote {onnx_path} after {global_step} steps in {time.time() - start:.0f} s")
    return onnx_path


def warm_start_data(args: Args, env: TrainEnv, out: Path):
    """(demonstrations, the DAgger callable for behaviour_clone, stats) of the expert warm start.

    ``expert_dests_per_field > 0``: the strategy's Dijkstra expert flies fresh
    pairs on every training field (label tables from one reverse Dijkstra per
    destination); DAgger flies the cloned policy over the same pairs and the
    tables label every state it visits. Otherwise ``--expert`` names a file
    of demonstrations and DAgger flies the training pools' pairs.
    """
    t0 = time.time()
    if args.expert_dests_per_field > 0:
        pairs = demos.expert_pairs(args.od, env.world, args.strategy, args.expert_dests_per_field,
                                   args.expert_pairs_per_dest, args.seed)
        tables = demos.label_tables(env.world, pairs, args.strategy)
        t_tables = time.time() - t0
        obs, mask, act, paths, rows = demos.fly(env.world, pairs, args.strategy, tables, None,
                                                args.expert_detour_prob, args.seed)

        def regrets_of(o, r):
            return demos.regret_labels(env.world, pairs, r, o, args.strategy) if args.bc_temperature > 0 else None
        stats = {"pairs": len(pairs), "tables": len(tables), "tables_s": round(t_tables, 1),
                 "expert_success": float(np.mean([p["cause"] == "success" for p in paths])),
                 "states": int(len(act)), "wall_s": round(time.time() - t0, 1),
                 "objective": list(demos.expert_objective(args.strategy))}
        print(f"expert {args.strategy}: {stats}", flush=True)

        def dagger(act_fn):
            o, m, a, _, r = demos.fly(env.world, pairs, args.strategy, tables, act_fn)
            return o, a, m, regrets_of(o, r)

        return as_demos(obs, act, mask, regrets_of(obs, rows)), dagger, stats
    data = load_expert(args.expert)
    if args.dagger_rounds <= 0 or not env.od_path:
        return data, None, {"aggregated_from": args.expert}
    pairs = demos.training_pairs(env.od_path, env.world, args.dagger_pairs_per_field, args.seed + 1)
    # The evaluation pairs are in every round, as they are in PPO's own draw
    # (eval_pair_fraction): the far one is where the cloned policy crashed
    # (measured: 3 of 18 training-field evaluation episodes).
    pairs += [(f, tuple(p["origin"]), tuple(p["dest"])) for f in range(env.world.n_fields)
              for p in env.world.eval_pairs] * 4

    def dagger_from_pools(act_fn):
        o, a = demos.dagger_states(env.world, pairs, args.strategy, lambda obs: act_fn(obs, None))
        return o, a, None

    return data, dagger_from_pools, {"aggregated_from": args.expert}


if __name__ == "__main__":
    train(parse_args(sys.argv[1:]))
