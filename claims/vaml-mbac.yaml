# VAML claim B3 (shared/protocols/vaml.md; VAML report Sec. 5.3, Fig. 3, Table 1, App. B): Algorithm 1, a SAC
# whose critic target averages the soft value over one-step model samples, with the model learned by MLE or by
# regularized VAML. Only the model loss differs between the two arms.
schema_version: 1
id: vaml-mbac
title: Value-aware model learning gives no end-task advantage over MLE in a model-based actor-critic
source:
  document: 001_a7f380dc83cfa939.txt
  reference: VAML report (shared/seeds/001_*), Sec. 5.3, Fig. 3, Algorithm 1, Table 1 and App. B
  statement: >-
    In a model-based actor-critic that uses one-step model samples in its critic target, training the model by
    (regularized) VAML instead of MLE lowers the model's value-aware error but gives no end-task advantage: MLE
    is as good on InvertedPendulum and better on Pusher.
paper_result:
  summary: >-
    Fig. 3, 4 runs per arm (mean +- 1 s.d.): InvertedPendulum-v2, both arms reach ≈1000 by 30k steps, reg-VAML
    with lower value-aware error (≈0.4 vs 2-5) and worse NLL; Pusher-v2 at 60k steps, MLE ≈ -110, reg-VAML
    ≈ -210 (values read off the plots, shared/protocols/vaml.md).
  seeds: 4
experiment:
  kind: rl
  tasks: [InvertedPendulum-v5, Pusher-v5]
  conditions:
    mle:
      algorithm: mbac
      label: MBAC, MLE model
      hyperparameters:
        mle_coefficient: 1.0
        mle_coefficient_schedule: constant
      notes: Algorithm 1 with the MLE coefficient alpha = 1 (Eq. 10), every other setting from Table 1 / App. B.
    reg-vaml:
      algorithm: mbac
      label: MBAC, regularized VAML model
      hyperparameters:
        mle_coefficient: 0.001
        mle_coefficient_schedule: linear_decay
      notes: >-
        alpha = 1 for the first fit on the random warm-up data, then 0.001 falling linearly to 0 at the last
        step (Sec. 5.3); the VAML term under the agent's current soft value, pathwise through model samples.
metric:
  name: final_return
  last_evals: 3
  normalize:
    InvertedPendulum-v5:
      min: 5.1
      max: 1000.0
      source: >-
        min: uniform-random policy, `harness random-score InvertedPendulum-v5 --episodes 100 --seed 0`;
        max: the task's maximum return (1 per step for 1000 steps), which both arms reach in Fig. 3
    Pusher-v5:
      min: -150.3
      max: -110.0
      source: >-
        min: uniform-random policy, `harness random-score Pusher-v5 --episodes 100 --seed 0` (-150.30);
        max: the MLE arm at 60k steps on Pusher-v2, Fig. 3 (read off the plot, shared/protocols/vaml.md)
budgets:
  smoke:
    tasks: [InvertedPendulum-v5]
    seeds: 2
    steps: 600
    eval_every: 200
    eval_episodes: 2
    overrides:
      mle: {start_steps: 300, update_after: 300, model_every: 100, model_first_max_epochs: 20}
      reg-vaml: {start_steps: 300, update_after: 300, model_every: 100, model_first_max_epochs: 20}
    notes: "Plumbing only; 300 random steps, 300 updates and 4 model refits per run, InvertedPendulum only (Pusher's reward code is tested in tests/test_mbac.py)."
  reduced:
    tasks: [InvertedPendulum-v5]
    seeds: 3
    steps: 30000
    eval_every: 2000
    eval_episodes: 10
    notes: >-
      InvertedPendulum at the paper's 30k steps and settings, 3 of its 4 runs per arm. Measured on one shared
      core: an MLE run ~10 min (33 env steps/s with updates), a reg-VAML run ~25-30 min (14 steps/s: a later
      refit costs 11.5 s against MLE's 0.9 s, the VAML loss and its validation running through the actor and
      target critics), so ~2 CPU-hours, ~1 h on 2 cores. Pusher (60k steps, 250 refits per run) would add
      ~5.5 CPU-hours at 3 seeds, so the reduced verdict rests on InvertedPendulum, where the paper saw no
      difference; the Pusher half of the claim (MLE better) needs the paper budget.
  paper:
    seeds: 4
    steps: {InvertedPendulum-v5: 30000, Pusher-v5: 60000}
    eval_every: 2000
    eval_episodes: 10
    notes: Fig. 3's horizons (InvertedPendulum to 30k, Pusher to 60k steps) and its 4 runs per arm; App. B's evaluation.
verdict:
  compare: {x: reg-vaml, y: mle}
  supported_if: >-
    probability_of_improvement.ci_high < 0.7 and probability_of_improvement.ci_low <= 0.5
    and final_return.mle.invertedpendulum-v5.point >= 900
  contradicted_if: >-
    probability_of_improvement.ci_low > 0.5 and final_return.mle.invertedpendulum-v5.point >= 900
  rationale: >-
    The claim is a null result, so support needs positive evidence of no advantage, not a failure to find one.
    P(reg-VAML > MLE), stratified over tasks, is 0.5 when the arms are equal. Supported when the whole 95% CI
    lies below 0.7 (reg-VAML beats MLE in fewer than 70% of run pairings: no large advantage; the same margin
    as sac-reference) and its lower end is not above 0.5; contradicted when the whole CI lies above 0.5
    (reg-VAML reliably better: an advantage exists); otherwise inconclusive. Both rules also require the MLE
    arm to solve InvertedPendulum (mean final return >= 900; the paper: ≈1000 by 30k steps): a broken
    model-based agent would make both arms equally bad, and equal failure is no evidence about VAML. Written
    before any run of this claim.
deviations:
  - "Gymnasium v5 tasks on mujoco>=3 (the paper: gym v2 on mujoco-py). InvertedPendulum-v5 pays 0 on the terminating step; Pusher-v5 computes its distance rewards after the physics step and has a denser object (see the task notes). The known reward functions (harness/envs/known_rewards.py) are v5's."
  - "The agent acts in [-1, 1], rescaled to each task's action range (harness/tasks.py::make_env); the known rewards rescale back."
  - "A single dynamics model, not an ensemble, as the paper (App. B)."
  - "The model fit is the harness's Adam loop (harness/algorithms/dynamics_model.py::fit_model), not PyTorch Lightning: same holdout, epoch limits, step limit, patience and any-decrease improvement; the last (not the best) weights are kept, as Lightning's EarlyStopping does. One Adam state is kept across refits (the paper does not say whether its optimizer is re-created)."
  - "The soft value V(s) = E_pi[min Qbar - alpha log pi] in the VAML loss and the logged value-aware error uses the target critics and one policy sample per state; the report does not say how many."
  - "The value-aware error and NLL are logged at each refit on that refit's 20% holdout (the paper does not say which data its Fig. 3 errors are on)."
  - "Actor and critic biases start at zero under Glorot init (App. B says 'Glorot initialization with default parameters'; PyTorch's xavier_uniform_ initializes weights only)."
  - "Table 1's 'actor max/min logvar 2/-20' is read as SAC's usual clamp of the policy's log std to [-20, 2] (softlearning, SB3); read literally as a log-variance clamp it would be log std in [-10, 1]."
  - "reduced budget: InvertedPendulum only and 3 of the paper's 4 runs per arm."
