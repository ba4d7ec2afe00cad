# VAML claim B1 (Sec. 5.1, Fig. 1, App. C): on an artificial environment whose dynamics are a random MLP, a
# value-aware model (VAML) gives no clear, consistent advantage over MLE in test value-aware error, whether the
# model class contains the true dynamics (realizable) or lacks a hidden layer (unrealizable).
schema_version: 1
id: vaml-realizability
title: VAML gives no clear, consistent advantage over MLE in value-aware error, realizable or not
source:
  document: 001_a7f380dc83cfa939.txt
  reference: The VAML-in-deep-RL report (Sec. 5.1, Fig. 1, App. C) and the authors' script for this experiment
  statement: >-
    "The realizable setting results are somewhat surprising, with VAML beating MLE by a small margin even
    though the true dynamics are in the model class. [...] the Gaussian variance learned by VAML tends to 0
    [...] VAML provides a narrow and inconsistent advantage over MLE, with highly overlapping error bars in
    most cases. Therefore, we cannot ascertain that VAML is better than MLE in this artificial setting."
    Tested here: VAML does not give a clear, consistent advantage over MLE in test value-aware error,
    realizable or not; and (reported, not judged) VAML's learned variance collapses toward zero.
paper_result:
  summary: >-
    Fig. 1: test value-aware error of about 0.03-0.06 in every (h, realizability, alpha) cell, error bars
    (1 s.d. over 5 repetitions) overlapping; realizable: VAML slightly below MLE; unrealizable: VAML's advantage
    narrow and inconsistent. Example (unrealizable, h = 1024): VAML 0.042, MLE 0.044, reg-VAML 0.080 (raw row
    in shared/protocols/vaml.md; the other cells were not available as numbers).
  seeds: 5
experiment:
  kind: model_learning
  tasks: [vaml-artificial-h32, vaml-artificial-h64, vaml-artificial-h128, vaml-artificial-h256,
          vaml-artificial-h512, vaml-artificial-h1024]
  conditions:
    mle:
      algorithm: vaml_model_fit
      label: MLE (alpha = 1)
      hyperparameters:
        mle_coefficient: 1.0
      notes: Eq. 6, the Gaussian negative log-likelihood.
    vaml:
      algorithm: vaml_model_fit
      label: VAML (alpha = 0)
      hyperparameters:
        mle_coefficient: 0.0
      notes: Eq. 9, the value-aware loss alone (K = 10 pathwise samples).
    reg-vaml:
      algorithm: vaml_model_fit
      label: reg-VAML (alpha = 0.001)
      hyperparameters:
        mle_coefficient: 0.001
      notes: Eq. 10 with the report's 'regularized VAML' coefficient.
metric:
  # The claim's premise (Sec. 5.1) is that value-awareness should pay off where the model class cannot hold the
  # true dynamics: the unrealizable model's test value-aware error is the headline number; the verdict reads
  # both realizabilities from the per-task statistics.
  name: value_aware_error_unrealizable
budgets:
  smoke:
    tasks: [vaml-artificial-h32]
    seeds: 2
    overrides:
      mle: {train_transitions: 2000, test_transitions: 200, max_epochs: 3, eval_samples: 20}
      vaml: {train_transitions: 2000, test_transitions: 200, max_epochs: 3, eval_samples: 20}
      reg-vaml: {train_transitions: 2000, test_transitions: 200, max_epochs: 3, eval_samples: 20}
    notes: "Plumbing only (2,000 transitions, 3 epochs): seconds per run."
  reduced:
    tasks: [vaml-artificial-h32, vaml-artificial-h128, vaml-artificial-h512]
    seeds: 3
    notes: >-
      Three of the six widths (the smallest, a middle one and the second largest) at 3 seeds; the full data and
      training settings of App. C, not cut: single runs measured on one core took 20-45 s (h = 32: 24 s, h = 128:
      20 s, h = 512: 25-45 s; every fit stopped early within 4-12 epochs), about 12 CPU-minutes for the 27 runs.
      A fit that kept improving would run up to 1000 epochs (at h = 512, up to about an hour).
  paper:
    seeds: 5
    notes: "App. C and Sec. 5.1: all six widths, 5 repetitions (the authors' script ran 4)."
verdict:
  supported_if: >-
    (value_aware_error_realizable.vaml.vaml-artificial-h32.ci_low >= value_aware_error_realizable.mle.vaml-artificial-h32.point
     or value_aware_error_realizable.vaml.vaml-artificial-h128.ci_low >= value_aware_error_realizable.mle.vaml-artificial-h128.point
     or value_aware_error_realizable.vaml.vaml-artificial-h512.ci_low >= value_aware_error_realizable.mle.vaml-artificial-h512.point)
    and
    (value_aware_error_unrealizable.vaml.vaml-artificial-h32.ci_low >= value_aware_error_unrealizable.mle.vaml-artificial-h32.point
     or value_aware_error_unrealizable.vaml.vaml-artificial-h128.ci_low >= value_aware_error_unrealizable.mle.vaml-artificial-h128.point
     or value_aware_error_unrealizable.vaml.vaml-artificial-h512.ci_low >= value_aware_error_unrealizable.mle.vaml-artificial-h512.point)
  contradicted_if: >-
    (value_aware_error_realizable.vaml.vaml-artificial-h32.ci_high < value_aware_error_realizable.mle.vaml-artificial-h32.ci_low
     and value_aware_error_realizable.vaml.vaml-artificial-h128.ci_high < value_aware_error_realizable.mle.vaml-artificial-h128.ci_low
     and value_aware_error_realizable.vaml.vaml-artificial-h512.ci_high < value_aware_error_realizable.mle.vaml-artificial-h512.ci_low)
    or
    (value_aware_error_unrealizable.vaml.vaml-artificial-h32.ci_high < value_aware_error_unrealizable.mle.vaml-artificial-h32.ci_low
     and value_aware_error_unrealizable.vaml.vaml-artificial-h128.ci_high < value_aware_error_unrealizable.mle.vaml-artificial-h128.ci_low
     and value_aware_error_unrealizable.vaml.vaml-artificial-h512.ci_high < value_aware_error_unrealizable.mle.vaml-artificial-h512.ci_low)
  rationale: >-
    Written before any run of this claim. The statement is a negative one ("no clear, consistent advantage"),
    so it is judged per realizability over the widths both the reduced and the paper budget run (h = 32, 128,
    512; a rule naming a width a budget skips could never hold there). A clear, consistent advantage is VAML's
    whole 95% CI of the mean test value-aware error below MLE's whole CI at every one of those widths: if that
    happens in either realizability the statement is contradicted. Absence of such an advantage is not evidence
    by itself (few seeds give wide CIs that fail every test), so support needs positive evidence in each
    realizability: at least one width where even VAML's lower CI bound is at or above MLE's point estimate,
    i.e. where VAML is shown not to be better. Anything else is inconclusive. The two rules cannot both hold.
    reg-VAML, the NLL gap between the realizable and unrealizable models, and the predicted std (the
    variance-collapse sub-claim) are reported in the figures and tables, not judged.
deviations:
  - >-
    The VAML loss is Eq. 9's mean squared value gap; the authors' code halves it. With alpha in {0, 1} the half
    only rescales the loss (Adam is scale-invariant up to its epsilon); at alpha = 0.001 it moves the balance
    between the two terms by a factor of 2.
  - >-
    Early stopping follows PyTorch Lightning's EarlyStopping as the authors' script used it (patience 3, any
    decrease is an improvement, the last weights are kept, not the best); the validation loss is the training
    loss (Eq. 10) on the 20% holdout.
  - >-
    The models are fit on all 50,000 training transitions only; the authors' script also refits on 10 smaller
    subsets (5,000 to 45,000), which Fig. 1 does not show.
  - >-
    The report gives no init for the true dynamics or the models; both use PyTorch's default Linear init (the
    authors' script builds them with its library's default spec). The value function's orthogonal init uses
    gain 1 with zero biases (App. C: "orthogonal initialization with default parameters").
  - >-
    The log-variance bounds are fixed at [-20, 2] in the true dynamics and the models, as in the authors'
    script (fix_logvar_bounds = True), not learned as the protocol's general model description says.
  - >-
    Finding, not a change: the random residual dynamics blow states up over the 200-step horizon under every
    standard init (measured: PyTorch default, Glorot, orthogonal). With the default init, over 5 seeds and all six
    widths, the mean |s| is about 0.8 at reset, 2.5-2.9 at step 10, 4-6 at step 20, 14-330 at step 50 and
    2e4-1e12 at step 200 (`mean_abs_state_last_step` records it per run). Nothing is clipped or rescaled. Two consequences seen in the smoke runs and one reduced
    h = 512 run: the fitted models' test value-aware errors (1e4 and up) and NLLs are orders of magnitude above
    the report's 0.03-0.06, which is the size of the true model's noise floor (about 0.1-0.3 here; the value
    function is positively homogeneous, so the floor does not grow with |s|); and at |s| of 1e9 float32 cannot
    hold s' - s, so even the true
    model scored on its own (float32) samples is off its noise floor there (`value_aware_error_true`,
    `nll_true`). A shorter `horizon` is the knob that keeps states bounded; it is not turned here.
  - >-
    The test value-aware error uses 100 model samples per transition (the report does not say how many).
