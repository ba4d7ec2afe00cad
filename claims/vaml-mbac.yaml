# VAML claim B3 (VAML report Sec. 5.3, Fig. 3, Table 1, App. B; daml-for-ac experiments/experiment5.py): Algorithm 1, a SAC
# whose critic target averages the soft value over one-step model samples, with the model learned by MLE or by
# regularized VAML. Only the model loss differs between the two arms.
schema_version: 1
id: vaml-mbac
title: Value-aware model learning gives no end-task advantage over MLE in a model-based actor-critic
question: "Does a value-aware model give a model-based actor-critic no end-task advantage?"
source:
  document: 001_a7f380dc83cfa939.txt
  reference: VAML report, Sec. 5.3, Fig. 3, Algorithm 1, Table 1 and App. B; the authors' script daml-for-ac experiments/experiment5.py
  statement: >-
    In a model-based actor-critic that uses one-step model samples in its critic target, training the model by
    (regularized) VAML instead of MLE lowers the model's value-aware error but gives no end-task advantage: MLE
    is as good on InvertedPendulum and better on Pusher.
paper_result:
  summary: >-
    Fig. 3, 4 runs per arm (mean +- 1 s.d.): InvertedPendulum-v2, both arms reach ≈1000 by 30k steps, reg-VAML
    with lower value-aware error (≈0.4 vs 2-5) and worse NLL; Pusher-v2 at 60k steps, MLE ≈ -110, reg-VAML
    ≈ -210 (values read off the plots).
  seeds: 4
  values:
    - {task: InvertedPendulum-v5, value: 1000, steps: 30000,
       where: "Fig. 3, InvertedPendulum-v2: both arms reach it by 30k steps (read off the plot)"}
    - {task: Pusher-v5, condition: mle, value: -110, steps: 60000,
       where: "Fig. 3, Pusher-v2: the MLE arm at 60k steps (read off the plot)"}
    - {task: Pusher-v5, condition: reg-vaml, value: -210, steps: 60000,
       where: "Fig. 3, Pusher-v2: the reg-VAML arm at 60k steps (read off the plot)"}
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
        alpha = 1 for the first fit on the random warm-up data, then 0.001 falling linearly to 0 at 60k steps
        (Sec. 5.3; the authors' schedule); the VAML term under the agent's current soft value, pathwise through
        model samples.
metric:
  # The area under the learning curve (mean return over all evaluations): both arms reach InvertedPendulum's
  # maximum of 1000 (Fig. 3), where the final return ties and cannot rank them; how fast they get there can.
  name: mean_return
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
        max: the MLE arm at 60k steps on Pusher-v2, Fig. 3 (read off the plot)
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
      InvertedPendulum at the paper's 30k steps and settings, 3 of its 4 runs per arm. Measured before this
      rerun on one shared core: an MLE run ~10 min (33 env steps/s with updates), a reg-VAML run ~25-30 min
      (14 steps/s: a later refit costs 11.5 s against MLE's 0.9 s, the VAML loss and its validation running
      through the actor and target critics), so ~2 CPU-hours, ~1 h on 2 cores. Pusher (60k steps, 250
      refits per run) would add ~5.5 CPU-hours at 3 seeds, so the reduced verdict rests on InvertedPendulum,
      where the paper saw no difference; the Pusher half of the claim (MLE better) needs the paper budget.
      This rerun (corrected model, critic and metric), measured on 2 cores shared with other work: MLE runs
      19-46 min, reg-VAML 50-75 min (summed wall time of its resumed segments), 4.7 CPU-hours as recorded.
  paper:
    seeds: 4
    steps: {InvertedPendulum-v5: 30000, Pusher-v5: 60000}
    eval_every: 2000
    eval_episodes: 10
    notes: Fig. 3's horizons (InvertedPendulum to 30k, Pusher to 60k steps) and its 4 runs per arm; App. B's evaluation.
controls:
  mle-arm-learned:
    kind: adequacy
    rule: mean_t.final_return.mle.invertedpendulum-v5.point >= 900
    rationale: >-
      A broken model-based agent makes both arms equally bad, and equal failure says nothing about VAML. The MLE
      arm must solve InvertedPendulum (mean final return of at least 900; Fig. 3: about 1000 by 30k steps).
  judged-metric-has-headroom:
    kind: adequacy
    rule: mean_t.mean_return.mle.invertedpendulum-v5.ci_high < 950
    rationale: >-
      The rules ask whether reg-VAML beats MLE by more than 50 (5% of the return range) in mean return over the
      run. If MLE's mean return were within 50 of the task's maximum of 1000, no advantage of that size would be
      possible and "no advantage" would hold by construction (the audit's finding on the first version of this
      claim, whose final return sat at the 1000 ceiling).
verdict:
  compare: {x: reg-vaml, y: mle}
  confidence: 0.975  # 1 - 0.05 / 2: contradicted_if joins the two parts with `or` (see the amendment of 2026-12-18)
  parts:
    invertedpendulum:
      statement: MLE is as good as reg-VAML on InvertedPendulum (no end-task advantage from the value-aware model).
      supported_if: paired_difference.mean_return.reg-vaml.mle.invertedpendulum-v5.ci_high < 50
      contradicted_if: paired_difference.mean_return.reg-vaml.mle.invertedpendulum-v5.ci_low > 50
    pusher:
      statement: MLE is better than reg-VAML on Pusher (Fig. 3, 60k steps; about -110 against -210).
      supported_if: paired_difference.mean_return.reg-vaml.mle.pusher-v5.ci_high < 0
      contradicted_if: paired_difference.mean_return.reg-vaml.mle.pusher-v5.ci_low > 0
      rationale: >-
        Written before any Pusher run. "Better" is read as the whole paired interval of reg-VAML - MLE in mean
        return below 0 (MLE ahead at the same seed); contradicted when it lies wholly above 0 (reg-VAML ahead).
        The paper's gap (about 100 of a 40-point random-to-MLE range) is far larger than any margin would be, so
        no margin is set.
  rationale: >-
    Rewritten (see amendments). The claim is a null result ("no end-task advantage"), so support needs
    positive evidence that any advantage is small, not a failure to find one. The two arms of one seed are the
    same run until the first refit after the warm-up (same environment seed, random warm-up, first fit with
    alpha = 1), so they are compared by the paired per-seed difference of the mean return over all evaluations
    (reg-VAML - MLE), with a Student-t 97.5% interval over the seeds (see the amendment of 2026-12-18). Supported when the whole interval lies
    below +50 (any advantage of reg-VAML is under 5% of the 0-1000 return range); contradicted when it lies
    wholly above +50 (a clear advantage); otherwise inconclusive. The two cannot both hold. Both need the
    controls: the MLE arm learned and its mean return leaves room for a 50-point advantage. P(reg-VAML > MLE)
    is reported beside it, not judged (3 or 4 runs per arm cannot give it an interval narrower than the rule).
    Read the margin with that in mind: in the committed reduced runs the first 7, 9 and 8 of the 15
    evaluations are identical between the arms of seeds 0, 1 and 2, so a +50 margin on the mean over all 15
    is one of 94, 125 and 107 on the evaluations that differ.
amendments:
  - date: "2026-12-16"
    what: >-
      Metric final_return -> mean_return (area under the learning curve); rules on the paired per-seed
      difference with a t interval (they read a bootstrap CI of P(reg-VAML > MLE)); the MLE-solves-it condition
      moved into a control, and a headroom control added.
    why: >-
      An audit showed the first version could not fail: MLE's final return sat at the 1000 ceiling, so
      P(reg-VAML > MLE) <= 0.5 in every resample and "supported" held automatically. Its result (supported,
      P = 0.33 [0.00, 0.50]) was seen; the model's head init and bounds were also corrected (see deviations),
      so every run is new. Nothing of the corrected runs had been seen when these rules were written.
  - date: "2026-12-18"
    what: >-
      The rules are written in two parts, as the claim states it: `invertedpendulum` (the rules above,
      unchanged) and `pusher` (MLE better: the paired interval of reg-VAML - MLE below 0). The claim is supported
      only when both are. Every interval the rules and controls read is a 97.5% interval (1 - 0.05 / 2) instead
      of 95%, since contradicted_if now joins two parts with `or`.
    why: >-
      An audit found "supported" printed for a claim whose Pusher half was never run. A part whose task a budget
      does not run is now "not tested" there, and the claim cannot be supported with a part not tested: the
      reduced verdict becomes inconclusive (InvertedPendulum supported, Pusher not tested). The InvertedPendulum
      result had been seen; no Pusher run has been made.
deviations:
  - "Gymnasium v5 tasks on mujoco>=3 (the paper: gym v2 on mujoco-py). InvertedPendulum-v5 pays 0 on the terminating step; Pusher-v5 computes its distance rewards after the physics step and has a denser object (see the task notes). The known reward functions (harness/envs/known_rewards.py) are v5's."
  - "The agent acts in [-1, 1], rescaled to each task's action range (harness/spec/tasks.py::make_env); the known rewards rescale back."
  - "A single dynamics model, not an ensemble, as the paper (App. B)."
  - "The model fit is the harness's Adam loop (harness/algorithms/dynamics_model.py::fit_model), not PyTorch Lightning: same holdout, epoch limits, step limit, patience and any-decrease improvement; each refit ends with its best validation epoch's weights, as raylab's model trainer restores them (raylab 0.14.17, raylab/policy/model_based/lightning.py:226-229, :420-425). One Adam state is kept across refits, as the authors' code builds one optimizer (daml-for-ac vmac/agents/dyna_sac/policy.py:79)."
  - "The critic learns at fresh policy actions a ~ pi(s), not the replay's: the authors' code sets `old_actions: False` (daml-for-ac experiments/experiment5.py:20), which selects raylab's DynaQLearning (raylab 0.14.17, raylab/policy/losses/dyna.py:110-123); the report's Eq. 7 samples (s, a) from the replay (`critic_actions: replay`)."
  - "The actor and critic are initialized as the authors' code does (raylab_init in harness/algorithms/mbac.py: Glorot hidden layers with the ReLU gain sqrt(2), zero biases, PyTorch's default on the critic's output layer); App. B says 'Glorot initialization with default parameters' (`network_init: glorot`, gain 1 on every layer)."
  - "The soft value V(s) = E_pi[min Qbar - alpha log pi] in the VAML loss and the logged value-aware error uses the target critics and one policy sample per state; the report does not say how many."
  - "The model is built as the authors' script builds it (daml-for-ac experiments/experiment5.py:55-63 on raylab 0.14.17): 128x128 Swish encoder with Glorot-uniform weights and zero biases (`initializer = xavier_uniform`, raylab/torch/nn/init.py:72-76), raylab's NormalParams head (loc and log-scale layers orthogonal with gain 0.01, zero bias, raylab/torch/nn/modules/dist_params.py:91-106), its log std softly in the fixed [-20, 2] (experiment5.py:59 `fix_logvar_bounds`; raylab/policy/modules/model/stochastic/single.py:203-205). Table 1 calls these 'model max/min logvar 2/-20'; raylab applies them to the log std (dist_params.py:113-118), which is the default here (`model_bounded: log_variance` reads Table 1 literally). An earlier version used Glorot on the head too and learned log-variance bounds."
  - "The VAML loss and the logged value-aware error are halved as in the authors' code (daml-for-ac vmac/policy/losses/vaml.py:38), c = 1/2; Eq. 9 prints c = 1 (`model_value_gap_scale: 1.0`)."
  - "reg-VAML's MLE coefficient falls linearly from 0.001 after the warm-up to 0 at 60k steps whatever the task, as the authors' schedule (experiment5.py:13, :24, timesteps_total = 6e4), so at the end of a 30k InvertedPendulum run it is still 0.0006; the report's 'towards 0 throughout training' would reach 0 at the run's last step (`mle_coefficient_decay_end: null`)."
  - "The value-aware error and NLL are logged at each refit on that refit's 20% holdout (the paper does not say which data its Fig. 3 errors are on)."
  - "Table 1's 'actor max/min logvar 2/-20' is read as SAC's usual clamp of the policy's log std to [-20, 2] (softlearning, SB3); read literally as a log-variance clamp it would be log std in [-10, 1]."
  - "reduced budget: InvertedPendulum only (the paper also runs Pusher) and 3 of the paper's 4 runs per arm."
