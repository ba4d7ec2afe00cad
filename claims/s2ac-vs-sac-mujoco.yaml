# S2AC claim A1 (Fig. 8): S2AC against SAC on five MuJoCo tasks, aggregated with rliable. Two SACs, because the
# verdict may depend on which SAC is the baseline: Haarnoja et al.'s automatic-temperature SAC, and the
# fixed-temperature, SpinningUp-style SAC the S2AC authors' code compared against.
schema_version: 1
id: s2ac-vs-sac-mujoco
title: S2AC matches SAC on four MuJoCo tasks and beats it on Humanoid
question: "Is S2AC as good as SAC on MuJoCo and better on Humanoid?"
source:
  document: 000_593ad1c11251658b.txt
  reference: Messaoud et al., S2AC (ICLR 2024), Sec. 4.3 and Fig. 8 (rliable IQM and probability of improvement)
  statement: >-
    S2AC is as good as SAC on four tasks and better, more sample-efficient, on Humanoid; amortized S2AC is
    slightly lower but still significantly better than the baselines.
paper_result:
  summary: >-
    Fig. 8: normalized IQM and probability of improvement of S2AC over SAC with 95% stratified bootstrap CIs,
    5 seeds, gym v2 tasks at 1M (3M Ant/HalfCheetah) steps; per-task returns were not recoverable. Reviewers
    noted the large CI overlap with 5 seeds.
  seeds: 5
experiment:
  kind: rl
  tasks: [Hopper-v5, Walker2d-v5, HalfCheetah-v5, Ant-v5, Humanoid-v5]
  conditions:
    s2ac:
      algorithm: s2ac
      label: S2AC(φ,θ)
      notes: The authors' code defaults with L = 3 SVGD steps (their MuJoCo README), parametrized q0.
    s2ac-amortized:
      algorithm: s2ac
      label: S2AC amortized
      hyperparameters:
        amortized: true
      notes: The same agent, acting at evaluation with f(s, xi) trained along the Stein direction.
    sac:
      algorithm: sac
      label: SAC (Haarnoja, auto-α)
      notes: Haarnoja et al. 2018b defaults (harness/spec/hyperparameters/sac.py), checked against SB3 by sac-reference.
    sac-fixed:
      algorithm: sac
      label: SAC (authors' baseline, α = 0.2)
      hyperparameters:
        alpha: 0.2
        learning_rate: 0.001
        batch_size: 100
        update_every: 50
        gradient_steps: 50
      notes: >-
        The SpinningUp-style SAC in the S2AC authors' code
        (SafaMessaoud/S2AC-Energy-Based-RL-with-Stein-Soft-Actor-Critic@07b7e7c STAC/actors/actor_sac.py;
        fixed alpha STAC/main.py:39-40).
  comparisons:
    - {x: s2ac, y: sac-fixed}
    - {x: s2ac-amortized, y: sac}
metric:
  name: final_return
  last_evals: 3
  normalize:
    Hopper-v5: {min: 18.5, max: 3370.0, source: "min: harness random-score Hopper-v5 (100 episodes, seed 0); max: SAC at 1M steps, Haarnoja et al. 2018b (protocol)"}
    Walker2d-v5: {min: 2.8, max: 3740.0, source: "min: harness random-score Walker2d-v5; max: SAC at 1M steps, Haarnoja et al. 2018b (protocol)"}
    HalfCheetah-v5: {min: -286.0, max: 10400.0, source: "min: harness random-score HalfCheetah-v5; max: SAC at 1M steps, Haarnoja et al. 2018b (protocol)"}
    Ant-v5: {min: -42.3, max: 3720.0, source: "min: harness random-score Ant-v5; max: SAC at 1M steps, Haarnoja et al. 2018b (protocol)"}
    Humanoid-v5: {min: 115.5, max: 5200.0, source: "min: harness random-score Humanoid-v5; max: SAC at 1M steps, Haarnoja et al. 2018b (protocol)"}
budgets:
  smoke:
    tasks: [Hopper-v5]
    seeds: 2
    steps: 300
    eval_every: 100
    eval_episodes: 1
    overrides:
      s2ac: {start_steps: 100, update_after: 100, update_every: 50, gradient_steps: 2}
      s2ac-amortized: {start_steps: 100, update_after: 100, update_every: 50, gradient_steps: 2}
      sac: {start_steps: 100, update_after: 100}
      sac-fixed: {start_steps: 100, update_after: 100, gradient_steps: 2}
    notes: Plumbing only; a handful of updates per run.
  reduced:
    descriptive: true  # a rule cannot decide at this design (harness validate says which and why)
    tasks: [Hopper-v5]
    conditions: [s2ac, sac, sac-fixed]
    seeds: 3
    steps: 15000
    eval_every: 1500
    eval_episodes: 5
    overrides:
      s2ac: {start_steps: 5000}
      s2ac-amortized: {start_steps: 5000}
      sac: {start_steps: 5000, update_after: 1000}
      sac-fixed: {start_steps: 5000}
    notes: >-
      One S2AC update costs about 11x a SAC update here (ELU critics on 10 particles x 3 SVGD steps; harness
      bench), so 2 cores buy Hopper only, 15k steps (1.5% of 1M), 3 seeds, and the amortized variant is left to
      the smoke and paper budgets (it adds a second S2AC run per seed: about 70 CPU-minutes); the random start
      is cut to 5k steps for every condition alike. Early learning speed only: expect an inconclusive verdict.
      This budget tests the Hopper part only. Measured in the committed manifests: 0.28-0.33 s per S2AC step and
      0.03-0.05 s per SAC step (the cores shared), so the Humanoid part at the paper's design (5 seeds of S2AC
      and of SAC at 10M steps) would take about 4,700 CPU-hours at Hopper's cost per step, a lower bound
      (Humanoid's observation is 348-dimensional against Hopper's 11): no number of seeds at this budget
      reaches it.
  paper:
    seeds: 5
    steps: {Hopper-v5: 1000000, Walker2d-v5: 1000000, HalfCheetah-v5: 3000000, Ant-v5: 3000000, Humanoid-v5: 10000000}
    eval_every: 5000
    eval_episodes: 10
    notes: SAC's own budgets (Haarnoja et al.), 5 seeds as the paper.
verdict:
  compare: {x: s2ac, y: sac}
  confidence: 0.99  # 1 - 0.05 / 5: contradicted_if joins the five parts with `or` (see the amendment of 2026-12-18)
  parts:
    hopper:
      statement: S2AC is as good as SAC on Hopper.
      supported_if: task_probability_of_improvement.s2ac.sac.hopper-v5.ci_low > 0.3
      contradicted_if: task_probability_of_improvement.s2ac.sac.hopper-v5.ci_high < 0.5 and task_probability_of_improvement.s2ac.sac.hopper-v5.ci_low <= 0.3
    walker2d:
      statement: S2AC is as good as SAC on Walker2d.
      supported_if: task_probability_of_improvement.s2ac.sac.walker2d-v5.ci_low > 0.3
      contradicted_if: task_probability_of_improvement.s2ac.sac.walker2d-v5.ci_high < 0.5 and task_probability_of_improvement.s2ac.sac.walker2d-v5.ci_low <= 0.3
    halfcheetah:
      statement: S2AC is as good as SAC on HalfCheetah.
      supported_if: task_probability_of_improvement.s2ac.sac.halfcheetah-v5.ci_low > 0.3
      contradicted_if: task_probability_of_improvement.s2ac.sac.halfcheetah-v5.ci_high < 0.5 and task_probability_of_improvement.s2ac.sac.halfcheetah-v5.ci_low <= 0.3
    ant:
      statement: S2AC is as good as SAC on Ant.
      supported_if: task_probability_of_improvement.s2ac.sac.ant-v5.ci_low > 0.3
      contradicted_if: task_probability_of_improvement.s2ac.sac.ant-v5.ci_high < 0.5 and task_probability_of_improvement.s2ac.sac.ant-v5.ci_low <= 0.3
    humanoid:
      statement: S2AC is better than SAC on Humanoid.
      supported_if: task_probability_of_improvement.s2ac.sac.humanoid-v5.ci_low > 0.5
      contradicted_if: task_probability_of_improvement.s2ac.sac.humanoid-v5.ci_high < 0.5
  rationale: >-
    The claim as the paper states it, in five parts, each on one task's probability of improvement P(S2AC >
    SAC) with its score interval (99%: the claim is contradicted when any part is, an `or` of five). "As good
    as" on Hopper, Walker2d, HalfCheetah and Ant is non-inferiority: supported when the whole interval lies
    above 0.3 (SAC wins at most 70% of run pairings, about d = 0.74 on normal scores), the margin the harness
    uses for two implementations of one algorithm (sac-reference), contradicted when it lies below 0.5 and
    reaches 0.3 or below (SAC better by more than the margin could excuse). At the paper's 5 seeds per arm such
    an interval lies above 0.3 only when S2AC wins most pairings, so a part that is truly even is expected to
    stay inconclusive: the paper's design cannot show equivalence at this margin. "Better" on Humanoid is
    supported when the whole interval lies above 0.5, contradicted when below. Haarnoja's SAC is the primary
    baseline; the authors' fixed-temperature SAC is reported beside it, because the verdict may differ with the
    baseline.
amendments:
  - date: "2026-12-18"
    what: >-
      The single rule on P(S2AC > SAC) pooled over tasks (supported above 0.5, contradicted below) is replaced by
      five parts, one per task as the paper states the claim: non-inferiority (P above 0.3) on Hopper,
      Walker2d, HalfCheetah and Ant, superiority (P above 0.5) on Humanoid; every interval the rules read is a
      99% interval (1 - 0.05 / 5).
    why: >-
      An audit found the pooled rule unable to fit the claim: were the claim exactly true (even on four tasks,
      better on one) the pooled P is about 0.6, and at the paper's 5 seeds x 5 tasks its interval is roughly
      [0.43, 0.74], inconclusive by design. The reduced result (Hopper only, 3 seeds: not judged, P = 0.56)
      had been seen; at that budget four parts are not tested and Hopper's cannot decide at 3 seeds.
deviations:
  - "Gymnasium v5 tasks on mujoco>=3 (the paper: gym v2 on mujoco-py); see the task notes."
  - Normalization max values are SAC's 1M-step returns read off Haarnoja et al.'s plots (v2 tasks).
  - "S2AC: Q is evaluated on the pre-tanh particle and the target is exp(Q) without 1/α, as in the authors' code (switches score_input and score_temperature)."
  - S2AC evaluation acts with the max-Q particle at the final particles (the code took Q from the step before the last).
