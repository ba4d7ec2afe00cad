# LSP claim (Sec. 3.5, Lemma 1): on a deterministic tabular MDP, Monte-Carlo Q-learning from D episodes of the
# optimal policy, with a pessimistic init, derives the optimal policy with probability >= 1 - sum_i (1 - p(s_i))^D.
# Checked exactly (inclusion-exclusion) and by simulation on small random MDPs, against the bound as stated and as
# corrected.
schema_version: 1
id: lsp-tabular-lemma
title: "Lemma 1: pessimistic Monte-Carlo Q-learning from pi*'s episodes recovers pi* w.p. >= 1 - sum_i (1 - p(s_i))^D"
question: "Does the tabular lemma's recovery bound hold?"
source:
  document: 002_919fce176658d398.txt
  reference: The latent-space-policy report, Sec. 3.5 (Eq. 13, Lemma 1, Eq. 14)
  statement: >-
    "Assume that the optimal policy pi* is used as the behaviour policy and the tabular Q function Q-hat(s, a) is
    initialized pessimistically, i.e. Q-hat(s, a) <= -TR. When using Monte Carlo method to learn the Q function with
    D samples, with a probability of at least 1 - sum_{i=1}^{N} [1 - p(s_i)]^D [...] the policy derived from Q-hat
    will be the same as the optimal policy", with p(s) = sum_{t=0}^{T} p(s_t = s) (Eq. 13). Tested here: the bound
    as stated (Eq. 13's p, all N states) is below the exact probability that the derived policy equals pi*, on every
    random MDP and every D.
paper_result:
  summary: >-
    No numbers: the report states and proves the lemma (Sec. 3.5.2) and runs no experiment on it. The proof's
    Eq. 14 is a union bound, valid only with p(s) = P(s is visited in an episode); Eq. 13 defines p(s) as an
    expected visit count instead, and the statement sums over all N states, including states pi* never reaches.
experiment:
  kind: tabular
  tasks: [tabular-random-mdp, tabular-time-indexed]
  conditions:
    mc-q-learning:
      algorithm: mc_q_learning
      label: MC Q-learning, pessimistic init, pi* behaviour
      notes: >-
        First-visit Monte-Carlo Q-learning from D episodes of pi*, Q-hat initialized at -T R - 1; the derived
        policy is greedy in Q-hat (no action where all actions are tied, i.e. at an unvisited state).
metric:
  # The lemma's own inequality, read literally: the share of (MDP, D) cells where the exact probability is below it.
  name: stated_bound_violation_rate
budgets:
  smoke:
    seeds: 2
    overrides:
      mc-q-learning: {mdps: 3, trials: 50}
    notes: "Plumbing only (3 MDPs, 50 trials per MDP): about a second per run."
  reduced:
    descriptive: true  # a rule cannot decide at this design (harness validate says which and why)
    seeds: 3
    overrides:
      mc-q-learning: {trials: 1000}
    notes: >-
      50 random MDPs per run and task, every D in the sweep, 1,000 learning trials per MDP (standard error of an
      empirical success rate <= 0.016; the exact probabilities and bounds are not sampled). About 30 s per run on
      one core.
  paper:
    descriptive: true  # a rule cannot decide at this design (harness validate says which and why)
    seeds: 5
    notes: >-
      The report has no experiment; this is the harness's full setting (50 MDPs, 2,000 trials per MDP, 5 seeds,
      about a minute per run).
verdict:
  supported_if: >-
    stated_bound_violation_rate.mc-q-learning.tabular-random-mdp.point <= 0
    and stated_bound_violation_rate.mc-q-learning.tabular-time-indexed.point <= 0
  contradicted_if: >-
    stated_bound_violation_rate.mc-q-learning.tabular-random-mdp.point > 0
    or stated_bound_violation_rate.mc-q-learning.tabular-time-indexed.point > 0
  rationale: >-
    Written before any run of this claim. A lemma is a universal statement: one MDP and one D where the exact
    probability that the derived policy equals pi* is below the stated bound is a counterexample, so the claim is
    contradicted if the violation rate is above 0 on either task (its mean over seeds is > 0 iff some seed found a
    violation) and supported only if no seed finds one on either task (a mean of 0; the rates are never negative). The exact
    probability is computed, not sampled; the control on the empirical check (at most 1% of cells where the
    implemented algorithm's success rate is more than 4 standard errors from the exact value, about 0.01% by chance)
    makes sure that the exact formula describes the algorithm as implemented, else nothing is decided. The two
    rules cannot both hold. The bound with Eq. 13's p over reachable states only, the corrected bound (visit
    probabilities over reachable states; it must never be violated, and is tested to be), how far the stated bound
    exceeds the exact probability and how often it leaves [0, 1] are reported, not judged.
controls:
  exact-formula-describes-the-algorithm:
    kind: positive
    rule: >-
      empirical_mismatch_rate.mc-q-learning.tabular-random-mdp.point <= 0.01
      and empirical_mismatch_rate.mc-q-learning.tabular-time-indexed.point <= 0.01
    rationale: >-
      The exact success probability is what the lemma is checked against, so it must be the implemented
      algorithm's: at most 1% of (MDP, D) cells may have an empirical success rate (from the learning trials) more
      than 4 standard errors from the exact value (about 0.01% by chance).
amendments:
  - date: "2026-12-16"
    what: >-
      supported_if reads the violation rates' point (the mean over seeds, 0 only if no seed found a violation)
      instead of their bootstrap upper bound; the condition is the same, since both are 0 exactly when every
      seed's rate is 0.
    why: >-
      Percentile-bootstrap bounds may no longer decide a verdict (they cover ~77% at 3 seeds; harness validate
      refuses them). Nothing is judged differently. The first reduced result had been seen.
  - date: "2026-12-18"
    what: >-
      The empirical check (empirical_mismatch_rate <= 0.01 on both tasks) moved from both rules into the control
      exact-formula-describes-the-algorithm; the violation parts of the rules are unchanged.
    why: >-
      The verdict gate now uses each rule's false-verdict rate at its design (harness/design_rates.py). A
      violation rate's point above 0 is exact (a rate is never negative, so a truth of 0 shows no violation in
      any data), but the empirical check inside the rule was a sampled point on its boundary, a coin flip, which
      made the whole rule's rate about 64%. It never said anything about the lemma, only about the
      implementation, which is what a control is for. The reduced result (contradicted, mismatch rate 0) had
      been seen; no verdict can change while the control passes.
deviations:
  - >-
    The report leaves N, M, rho0, T, gamma and R free and gives no instances: the MDPs are random (N = 8 states or
    8 time steps x 2 states, M = 3 actions, rho0 a Dirichlet(1) over 2 random start states, T = 8, gamma = 0.95,
    rewards uniform in [-1, 1]); every default is a harness choice, named as such in harness/spec/hyperparameters/tabular.py.
  - >-
    An episode takes T actions, at t = 0..T-1 (Eq. 12's trajectory). Eq. 13 sums p(s_t = s) up to t = T, but s_T
    has no action, so Q is never learned there; p(s) here sums t = 0..T-1, the visits that update Q-hat. Counting
    s_T would only add more states the derived policy cannot be right on.
  - >-
    pi* is the discounted optimum (value iteration, gamma = 0.95): stationary and deterministic, as the lemma
    assumes ("a deterministic optimal policy pi*(s_t)"). A finite-horizon optimum is time-dependent unless the state
    carries the time, which the `tabular-time-indexed` task does. The lemma's argument uses only that the behaviour
    policy is deterministic and equal to the policy it is compared with.
  - >-
    The pessimistic init is -T R - 1, strictly below the lemma's -T R, so a pair seen once always beats an unseen
    one (a return of exactly -T R would tie at -T R).
  - >-
    "The policy derived from Q-hat" has no action at a state whose actions all still hold the init (unvisited):
    such a state counts as not recovered. An argmax tie-break would pick pi*'s action there by luck (1/M).
  - >-
    Finding, not a change: the violation is a definitional slip in Eq. 13. It defines p(s) as the expected
    number of visits to s in an episode, which exceeds 1 for a state visited more than once; then
    (1 - p(s))^D is negative for odd D, the stated bound 1 - sum_i (1 - p(s_i))^D rises above 1, and so above
    the exact probability (hence violations at every odd D). With p(s) the probability that s is visited at
    all, as the proof's union bound (Eq. 14) needs, over the states pi* reaches, the corrected bound is never
    violated: corrected_bound_violation_rate is 0 on every seed of both tasks.
  - >-
    Finding, not a change: on states pi* never reaches from rho0 nothing is learned, so "derived policy = pi*" on
    all N states has probability 0 whenever a state is unreachable; the corrected statement restricts it to the
    reachable states.
