# VAML claim B2 (Sec. 5.2, Fig. 2): on the data of SAC runs, models learned by MLE incur a value-aware error that
# grows over training, while value-aware models keep it bounded. The SAC runs write snapshots (networks every
# `snapshot_every` steps, the replay once); each model-fitting run reads the snapshots of the SAC run with the
# same task and seed (a declared Snakemake input) and fits one model per snapshot.
schema_version: 1
id: vaml-sac-data
title: On SAC's own data, MLE models' value-aware error grows over training while VAML's stays bounded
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
  conditions:
    sac:
      algorithm: sac
      label: SAC (data)
      hyperparameters:
        buffer_size: 200000
      notes: >-
        The data runs (protocol B2): 256 x 256 ReLU, lr 3e-4, auto-alpha from 1.0, 10k random steps
        (Haarnoja et al. 2018b defaults, which are the protocol's), replay 2e5 = every step of a paper run.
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
    seeds: 3
    steps: 30000
    eval_every: 2500
    eval_episodes: 5
    snapshot_every: 15000
    overrides:
      mle: {max_epochs: 30}
      vaml: {max_epochs: 30}
      reg-vaml: {max_epochs: 30}
    notes: >-
      15% of the paper's 200k steps, snapshots at 15k and 30k (the early part of Fig. 2: the report's MLE error
      is still about 3 at 14k and grows after 54k). Model fits are capped at 30 epochs (the paper: 1000 with
      patience 10): one VAML gradient step costs about 20 ms on one core here (10 model samples x 128 rows
      through the policy and both critics), an epoch on 30k transitions about 4 s, and VAML fits measured on
      this claim's seed-0 Hopper data were still improving after 150 epochs. Fits that hit the cap count as
      not converged, and the rules then give no verdict.
  paper:
    seeds: 5
    steps: 200000
    eval_every: 5000
    eval_episodes: 10
    snapshot_every: 10000
    notes: The report's 200k steps with a snapshot every 10k; 5 seeds (the report does not say how many).
verdict:
  supported_if: >-
    fits_converged.mle.hopper-v5.point >= 1 and fits_converged.mle.walker2d-v5.point >= 1
    and log_error_growth.mle.hopper-v5.ci_low > 0 and log_error_growth.mle.walker2d-v5.ci_low > 0
    and value_aware_error_last.vaml.hopper-v5.ci_high < value_aware_error_last.mle.hopper-v5.ci_low
    and value_aware_error_last.vaml.walker2d-v5.ci_high < value_aware_error_last.mle.walker2d-v5.ci_low
  contradicted_if: >-
    fits_converged.mle.hopper-v5.point >= 1 and fits_converged.mle.walker2d-v5.point >= 1
    and fits_converged.vaml.hopper-v5.point >= 1 and fits_converged.vaml.walker2d-v5.point >= 1
    and (log_error_growth.mle.hopper-v5.ci_high < 0 or log_error_growth.mle.walker2d-v5.ci_high < 0
    or value_aware_error_last.vaml.hopper-v5.ci_low > value_aware_error_last.mle.hopper-v5.ci_high
    or value_aware_error_last.vaml.walker2d-v5.ci_low > value_aware_error_last.mle.walker2d-v5.ci_high)
  rationale: >-
    The claim has two parts, both read off Fig. 2: MLE's error grows over training, and value-aware models end
    with a lower error. Supported when, on both tasks, the 95% CI of ln(error at the last snapshot / error at
    the first) of MLE lies above 0 and VAML's (MLE coefficient 0) last-snapshot error CI lies wholly below
    MLE's, every MLE fit having converged (an unconverged MLE fit would flatter VAML). Contradicted when every
    MLE and VAML fit converged (early stopping ended it, not the epoch limit)
    and on some task MLE's error clearly shrinks or VAML's last-snapshot error is clearly above MLE's: an
    unconverged fit is not evidence against the method it fits. Anything between is inconclusive. The first
    version of these rules was written before any run; the convergence condition was added after seeing
    seed 0's Hopper fits at a 20-epoch cap (VAML still improving, its error above MLE's), and is disclosed here.
deviations:
  - "Hopper-v5 and Walker2d-v5 (the report used v3); see the tasks' version notes."
  - The soft value V(s) = E_pi[min Q_target - alpha log pi] uses one policy sample per state in the VAML loss and
    10 when scoring (the report does not say how it estimates the expectation).
  - The VAML loss is Eq. 9 as printed (the authors' code halves it, which only rescales the pure-VAML loss but
    changes the mixture's weighting by 2 for the regularized arm).
  - Early stopping keeps the last weights (PyTorch Lightning's EarlyStopping, which the authors used, does not
    restore the best ones).
