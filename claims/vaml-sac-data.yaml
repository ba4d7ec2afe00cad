# VAML claim B2 (Sec. 5.2, Fig. 2): on the data of SAC runs, models learned by MLE incur a value-aware error that
# grows over training, while value-aware models keep it bounded. The SAC runs write snapshots (networks every
# `snapshot_every` steps, the replay once); each model-fitting run reads the snapshots of the SAC run with the
# same task and seed (a declared Snakemake input) and fits one model per snapshot.
schema_version: 1
id: vaml-sac-data
title: On SAC's own data, MLE models' value-aware error grows over training while VAML's stays bounded
question: "On SAC's data, does MLE's value-aware error grow while VAML's stays bounded?"
source:
  document: 001_a7f380dc83cfa939.txt
  reference: Value-aware model learning in deep RL (the VAML report), Sec. 5.2, Fig. 2, Fig. 4 and App. C
  statement: >-
    "The results show a trend of increasing value-aware error over the course of the algorithm when the model
    is trained via MLE. On the other hand, value-aware models keep the error under control throughout
    training; a promising sign that there's a qualitative difference between models learned via different
    methods."
paper_result:
  summary: >-
    Hopper-v3 and Walker2d-v3, SAC for 200k steps with checkpoints every 10k: MLE's test value-aware error
    grows from about 3 (Hopper, 14k steps) to hundreds after 54k steps; VAML and regularized VAML (MLE
    coefficient 0.001) stay between about 2 and 19 (values read off Fig. 2; no table; seeds not stated).
  seeds: null
experiment:
  kind: model_fit_on_runs
  tasks: [Hopper-v5, Walker2d-v5]
  data_condition: sac
  comparisons:
    - {x: vaml, y: mle}
    - {x: reg-vaml, y: mle}
  conditions:
    sac:
      algorithm: sac
      label: SAC (data)
      hyperparameters:
        buffer_size: 200000
      notes: >-
        The data runs: 256 x 256 ReLU, lr 3e-4, auto-alpha from 1.0, 10k random steps (Haarnoja et al. 2018b
        defaults; the report's Sec. 5.2 SAC), replay 2e5 = every step of a paper run.
    mle:
      algorithm: vaml_snapshot_fit
      label: MLE
      hyperparameters:
        mle_coefficient: 1.0
    vaml:
      algorithm: vaml_snapshot_fit
      label: VAML
      hyperparameters:
        mle_coefficient: 0.0
    reg-vaml:
      algorithm: vaml_snapshot_fit
      label: reg-VAML (0.001)
      hyperparameters:
        mle_coefficient: 0.001
      notes: The report's "regularized VAML", MLE coefficient 0.001.
metric:
  name: value_aware_error_last
budgets:
  smoke:
    tasks: [Hopper-v5]
    seeds: 2
    steps: 600
    eval_every: 300
    eval_episodes: 1
    snapshot_every: 300
    overrides:
      sac: {start_steps: 200, update_after: 100}
      mle: {max_epochs: 3, eval_samples: 10}
      vaml: {max_epochs: 3, eval_samples: 10}
      reg-vaml: {max_epochs: 3, eval_samples: 10}
    notes: Plumbing only; two snapshots of 300 and 600 steps.
  reduced:
    descriptive: true  # a rule cannot decide at this design (harness validate says which and why)
    conditions: [sac, mle, vaml]
    seeds: 3
    steps: 30000
    eval_every: 2500
    eval_episodes: 5
    snapshot_every: 15000
    overrides:
      mle: {max_epochs: 150, plateau_window: 10, plateau_tolerance: 0.01}
      vaml: {max_epochs: 150, plateau_window: 10, plateau_tolerance: 0.01}
    notes: >-
      15% of the paper's 200k steps, snapshots at 15k and 30k (the early part of Fig. 2: the report's MLE error
      is still about 3 at 14k and grows after 54k, so the growth half of the claim may not show yet at this
      budget); reg-VAML (reported in Fig. 2, not judged by the rules) is left out to save compute. The paper
      fits up to 1000 epochs with patience 10; here a fit also stops, converged, at the plateau criterion (its
      best validation loss improved by under 1% over the last 10 epochs), and at 150 epochs at most. The cap
      was sized by measurement before any fit of this claim was run: on seed 2's Walker2d data at 30k steps,
      with a 100-epoch cap and patience 10, the VAML fit stopped by patience at epoch 34 (best 23), where the
      plateau criterion also first held, and the MLE fit at epoch 98 (best 87), the plateau criterion first
      holding at epoch 64; 150 leaves half as much again over the slowest. One VAML epoch on 21k training
      transitions costs about 5 s on an idle core (10 model samples x 128 rows through the policy and both
      critics), an MLE epoch under 1 s.
  paper:
    seeds: 8
    steps: 200000
    eval_every: 5000
    eval_episodes: 10
    snapshot_every: 10000
    notes: >-
      The report's 200k steps with a snapshot every 10k; 8 seeds, the fewest at which the rules' distribution-free
      98.75% intervals exist (the report does not say how many it ran).
controls:
  fits-converged:
    kind: adequacy
    rule: >-
      fits_converged.mle.hopper-v5.point >= 1
      and fits_converged.mle.walker2d-v5.point >= 1
      and last_fit_converged.vaml.hopper-v5.point >= 1
      and last_fit_converged.vaml.walker2d-v5.point >= 1
    rationale: >-
      An unconverged fit is not evidence for or against the loss it minimizes: every fit a rule reads must end
      by early stopping or by the plateau criterion, not at the epoch cap, on every seed and task. The rules
      read MLE at both snapshots (its growth, last over first) and VAML at the last one only (the paired
      comparison), so MLE's fits must all converge (fits_converged, their share over both snapshots) and
      VAML's last ones (last_fit_converged, read off the run's snapshot_fit table).
verdict:
  confidence: 0.9875  # 1 - 0.05 / 4: see the amendment of 2026-12-16
  supported_if: >-
    median_exact.log_error_growth.mle.hopper-v5.ci_low > 0 and median_exact.log_error_growth.mle.walker2d-v5.ci_low > 0
    and paired_signed_rank.value_aware_error_last.vaml.mle.hopper-v5.ci_high < 0
    and paired_signed_rank.value_aware_error_last.vaml.mle.walker2d-v5.ci_high < 0
  contradicted_if: >-
    median_exact.log_error_growth.mle.hopper-v5.ci_high < 0 or median_exact.log_error_growth.mle.walker2d-v5.ci_high < 0
    or paired_signed_rank.value_aware_error_last.vaml.mle.hopper-v5.ci_low > 0
    or paired_signed_rank.value_aware_error_last.vaml.mle.walker2d-v5.ci_low > 0
  rationale: >-
    The claim has two parts, both read off Fig. 2: MLE's value-aware error grows over training, and
    value-aware models end with a lower one. The arms of one seed fit the same snapshots on the same split from
    the same initial model, so VAML is compared with MLE per seed at the last snapshot: the Hodges-Lehmann
    centre of the per-seed differences VAML - MLE with the exact Wilcoxon signed-rank interval
    (paired_signed_rank); MLE's growth is ln(error at the last snapshot / error at the first), per run, read as
    the median over seeds with its exact order-statistic interval (median_exact). Both intervals are
    distribution-free at 98.75% (verdict.confidence) and exist from 8 seeds. Supported when, on both tasks,
    MLE's growth interval lies above 0 and VAML's paired interval below 0. Contradicted when, on some task,
    MLE's error clearly shrinks or VAML's is clearly above MLE's. Otherwise inconclusive; the two cannot both
    hold. Either needs the fits-converged control.
amendments:
  - date: "2026-12-16"
    what: >-
      A fit now also converges when its best validation loss improved by under 1% over the last 10 epochs (it
      stops there); the epoch cap (150) was sized from two measured fits; reg-VAML is left out of the reduced
      budget; the convergence conditions moved from the rules
      into the fits-converged control; the comparison of VAML with MLE is the paired per-seed relative
      difference with a t interval (it was unpaired bootstrap CIs), and MLE's growth uses a t interval; the
      models' head init and bounds follow the authors' code (see deviations).
    why: >-
      An audit showed the rules could never fire: only early stopping counted as convergence, and with a
      30-epoch cap and patience 10 no fit stopped early. The first version's numbers (all unconverged) were
      seen. The convergence condition itself had been added after seeing seed 0's Hopper fits at a 20-epoch cap.
  - date: "2026-12-16"
    what: >-
      VAML against MLE reads the paired per-seed log ratio ln(VAML / MLE) instead of the relative difference
      (VAML - MLE) / MLE; both compare with 0, so "lower" means the same.
    why: >-
      The t interval of the mean relative difference covers ~72% on skewed errors (simulated); that of the log
      ratio covers 95% (tests/test_t_intervals.py), and harness validate now refuses relative-difference
      bounds. The reduced result (not judged: a VAML fit hit the epoch cap) had been seen; the runs are
      unchanged.
  - date: "2026-12-16"
    what: >-
      Every interval the rules and controls read is a 98.8% interval (verdict.confidence:
      0.9875, 1 - 0.05 / 4) instead of a 95% one; the thresholds are unchanged.
    why: >-
      Contradicted_if joins four comparisons with `or`, so with each part on its boundary the rule fired wrongly up to 4 times as
      often as one 95% bound (simulated on normal scores in tests/test_shipped_rule_rates.py: above the 5% aim).
      Bonferroni's 1 - 0.05 / 4 brings it back under 5%. The reduced results had been seen; the change widens
      every interval, so it can only turn a verdict into "inconclusive" or "not judged", never into its opposite.
  - date: "2026-12-22"
    what: >-
      The control fits-converged reads the fits the rules read: MLE's at both snapshots, as before, and VAML's
      at the last snapshot only (last_fit_converged), instead of VAML's at both.
    why: >-
      An audit found the control stricter than the rules: it failed (VAML's share 0.83) on one fit no rule
      reads, VAML's Hopper fit of seed 2 at the first (15k) snapshot, which ran into the 150-epoch cap. The
      reduced result (not judged) had been seen, and the audit had said what the verdict becomes: with this
      control passing, the rules read Walker2d's log ratio at 98.75%, [-1.20, 0.24], so "inconclusive". The
      rules and the runs are unchanged.
  - date: "2026-12-22"
    what: >-
      MLE's growth is read as the median over seeds with its exact order-statistic interval
      (median_exact.log_error_growth) instead of the Student-t interval of the mean, and VAML against MLE as the
      Hodges-Lehmann centre of the per-seed differences with the exact signed-rank interval
      (paired_signed_rank.value_aware_error_last) instead of the t interval of the mean log ratio; thresholds,
      comparisons and confidence unchanged. The paper budget runs 8 seeds (was 5) and is no longer declared
      descriptive: its rules decide there.
    why: >-
      harness validate found the t-interval rules firing wrongly above 5% at every number of seeds up to 30
      (supported_if 6.1% and contradicted_if 12.3% at 3 seeds, worst on log-normal and ceiling-tied scores), so
      no run could make this design decide. The distribution-free rules decide from 8 seeds per arm (design
      rates 0.5% and 1.6%). The reduced result (inconclusive at 3 seeds: Hopper's growth 0.6 [-2.4, 3.7],
      Walker2d's log ratio [-1.20, 0.24]) had been seen; at 3 seeds neither new rule can fire, so the reduced
      verdict stays inconclusive and descriptive, and the runs are unchanged.
deviations:
  - "Hopper-v5 and Walker2d-v5 (the report used v3); see the tasks' version notes."
  - >-
    The data runs' SAC updates from step 1,000 of its 10k random start (Haarnoja et al.'s update_after); the
    authors' SAC learns only after its warmup (learning_starts = warmup, daml-for-ac
    experiments/baselines/sac.py:59; --warmup 10,000 by default, :104-108), and observes the torso's x
    position (:74, exclude_current_positions_from_observation = False). So at the 15k snapshot our critic has
    had about 14k updates on a 10k-random replay and theirs far fewer. This, not the estimator (which matches
    theirs term for term, the deviation below), is the likeliest reason our MLE value-aware error at 15k
    (17.5-22.4 on Hopper) is about 7 times the authors' 2.77 at 14k with a comparable NLL: their own error
    grows steeply with SAC's training (2.77 at 14k, 12.2 at 24k, 16.4 at 34k, 50.2 at 44k, 253 at 54k,
    experiments/experiment1/results_Hopper-v3.csv, alpha = 1), and our 30k values (18.6-59.5) sit in their
    34k-44k range. About a factor 3 stays unexplained by the committed files (the x position, the SAC code,
    their single run). A rerun of the data runs should take update_after: 10000 (the authors'); it costs the
    whole claim (the fits read the data runs), about 6 CPU-hours at this budget.
  - >-
    The soft value V(s) = E_pi[min Q_target - alpha log pi] uses one policy sample per state, and the test
    value-aware error is the training VAML loss with K = 10 model samples, as the authors' test loss
    (daml-for-ac experiments/utils.py:98-108, experiments/models.py:69-78, experiments/experiment1.py:72-76).
  - >-
    The VAML loss and the reported value-aware error are halved as in the authors' code (daml-for-ac
    vmac/policy/losses/vaml.py:38), c = 1/2; Eq. 9 prints c = 1 (`value_gap_scale: 1.0`). The K-sample
    estimator's expectation exceeds Eq. 9 by c sum w^2 sigma^2 / K for a locally linear V (it rewards a smaller
    predicted variance); the authors' does the same.
  - >-
    The models are built as the authors' script builds them (daml-for-ac experiments/experiment1.py:86-101 on
    raylab 0.14.17): 32x32 Swish encoder, orthogonal weights (gain 1: Swish is not in raylab's gain table,
    raylab/torch/nn/init.py:28-34) and zero biases, raylab's NormalParams head (orthogonal gain 0.01, zero
    bias, raylab/torch/nn/modules/dist_params.py:91-106), its log std softly in the fixed [-20, 2]
    (experiment1.py:93; raylab/policy/modules/model/stochastic/single.py:203-205). An earlier version used the
    encoder's init on the head and bounded the log-variance.
  - >-
    Fits stop at the plateau criterion as well as by patience 10 (the authors': patience alone, up to 1000
    epochs, experiment1.py:137-139, :187): at this budget's epoch cap patience alone rarely ends a fit.
  - Early stopping keeps the last weights (PyTorch Lightning's EarlyStopping, which the authors' script used
    through the pre-1.0 `early_stop_callback` argument, experiments/experiment1.py:139, does not restore the best
    ones).
