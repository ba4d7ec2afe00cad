# LSP claim C (the LSP report's Secs. 3.3-3.5 and 4.2, Figs. 7-8): a one-level latent
# space policy is pretrained once per seed (the data condition); three arms with equal total budgets build on it:
# it continues training, a second level is stacked on it frozen, or a fresh policy learns with it as behaviour
# policy. The report says the gain of stacking comes from the behaviour policy, not from the new dynamics.
schema_version: 1
id: lsp-behaviour-policy
title: A pretrained LSP used as a behaviour policy matches or beats the same LSP with a level stacked on it
question: "Does a pretrained LSP as behaviour policy match or beat stacking a second level?"
source:
  document: 002_919fce176658d398.txt
  reference: >-
    The LSP report (10-708 Final Report, Investigating Max-Entropy Latent-Space Policies for HRL), Secs. 3.3-3.4
    and 4.2, Figs. 7-8
  statement: >-
    "We observe that with the help of behavior policy, our policy converges quickly and outperforms its
    behavior policy and the high level policy whose low-level policy is the same as the behavior policy. This
    shows that the benefit of using stacking multiple levels of LSP comes from a good behavior policy not from
    the transformation of environment." Also: "adding another level of policy does not introduce any
    observable improvement but we also did not observe any performance drop." Tested here: the behaviour
    baseline matches or beats the stacked two-level policy (reported, not judged: stacked vs continued,
    behaviour vs continued).
paper_result:
  summary: >-
    Figures only, no numbers or seed counts: on Humanoid (rllab), low level 3M or 6M steps then 3M for the
    second level, the behaviour baseline (behaviour phase 1M steps) ends above both the stacked policy and its
    behaviour policy (Fig. 8); on Ant (rllab) and Humanoid, stacking gives neither a gain nor a drop (Fig. 7).
experiment:
  kind: rl
  tasks: [Ant-v5, Humanoid-v5]
  env_kwargs:
    # rllab's Ant and Humanoid observe the torso's x, y; Gymnasium drops them by default.
    Ant-v5: {exclude_current_positions_from_observation: false}
    Humanoid-v5: {exclude_current_positions_from_observation: false}
  data_condition: pretrain
  conditions:
    pretrain:
      algorithm: lsp
      label: low level (pretrained)
      notes: The one-level LSP from scratch for the budget's data_steps; its final agent and replay are what the arms build on.
    one-level:
      algorithm: lsp
      label: one level, continued
      hyperparameters:
        initialize_from_pretrained: true
      notes: The pretrained low level trained on for the arms' steps (networks, optimizers, temperature and replay kept).
    stacked:
      algorithm: lsp_stacked
      label: two levels (stacked)
      notes: A second LSP level on the frozen low level (Sec. 3.3), started as the identity.
    behaviour:
      algorithm: lsp
      label: behaviour-policy baseline
      hyperparameters:
        behaviour_steps: 1000000
        behaviour_probability: 0.5
      notes: >-
        A fresh one-level LSP whose first 1M steps draw a Bernoulli(0.5) per episode to act with the pretrained
        low level or itself, both filling its replay (Sec. 4.2; the probability is not stated: a claim parameter).
    fresh:
      algorithm: lsp
      label: fresh one level (unaided)
      notes: >-
        A fresh one-level LSP trained for the arms' steps with no behaviour policy: what the behaviour arm's
        learner would do unaided. Where the arms' steps equal the pretraining's (reduced Ant, 50k; paper
        Humanoid, 3M) it repeats the pretraining run bit for bit, a cost accepted so that every budget has
        the arm; on paper Ant the arms' 3M steps are longer than the 1.5M-step low level.
  comparisons:
    - {x: stacked, y: one-level}
    - {x: behaviour, y: one-level}
    - {x: behaviour, y: fresh}
metric:
  name: final_return
  last_evals: 3
budgets:
  smoke:
    tasks: [Ant-v5]
    seeds: 1
    data_steps: 600
    steps: 600
    eval_every: 200
    eval_episodes: 1
    overrides:
      pretrain: {start_steps: 200, update_after: 200}
      behaviour: {behaviour_steps: 300, update_after: 200}
      stacked: {update_after: 200}
    notes: "Plumbing only: 600 pretraining and 600 arm steps on Ant."
  reduced:
    descriptive: true  # a rule cannot decide at this design (harness validate says which and why)
    tasks: [Ant-v5]
    seeds: 3
    data_steps: 50000
    steps: 50000
    eval_every: 5000
    eval_episodes: 5
    overrides:
      behaviour: {behaviour_steps: 16000}
    notes: >-
      Ant only, 3 seeds: a 50k-step low level then 50k steps per arm (the report: 1.5M or 3M, then 3M), the
      behaviour phase scaled with it (1M of 3M in the report, 16k of 50k here). Five 50k-step runs per seed (the
      pretraining and four arms); measured in the committed manifests: 18-60 min per run (14-45 env steps/s,
      the cores shared; 38 steps/s for the fastest pretraining). To settle it: a low level that passes the
      control (the report pretrains for 1M steps or more: about 7.3 CPU-hours per seed at 38 steps/s), then 4
      seeds per arm so that P(improvement) can reach 95%: about 29 CPU-hours of pretraining and 7 of arms, 36
      in all.
  paper:
    seeds: 5
    data_steps: {Ant-v5: 1500000, Humanoid-v5: 3000000}
    steps: 3000000
    eval_every: 10000
    eval_episodes: 10
    notes: "The report's shorter low-level budgets (Ant 1.5M, Humanoid 3M) then 3M steps per arm; seeds not stated in the report (5 here)."
verdict:
  compare: {x: behaviour, y: stacked}
  supported_if: probability_of_improvement.ci_low >= 0.4
  contradicted_if: probability_of_improvement.ci_high < 0.5 and probability_of_improvement.ci_low < 0.4
  rationale: >-
    "Matches or beats" is one-sided: P(behaviour > stacked), stratified over tasks, is 0.5 when they are equal
    and above when the baseline is better. Supported when the whole 95% CI is at or above 0.4 (the baseline
    loses at most 60% of run pairings: it is not meaningfully worse; the same 0.1 margin around equality as
    sac-reference's 0.7 upper limit, on the other side); contradicted when the whole CI lies below 0.5 (the
    stacked policy is reliably better); otherwise inconclusive. The report's stronger "outperforms" is shown by
    the point estimate and by the comparisons against the continued one-level arm, not judged. Written before
    any run of this claim.
controls:
  low-level-is-competent:
    kind: adequacy
    rule: mean_t.final_return_stochastic.pretrain.ant-v5.point >= 1000
    rationale: >-
      The report's explanation needs "a good behaviour policy" (Secs. 3.3, 4.2): a low level "close to the
      optimal policy". An Ant-v5 that stays healthy through the 1000-step episode earns 1000 from the healthy
      reward alone (1 per step; Gymnasium's Ant-v5 defaults); a low level whose mean final return is below that
      falls early or spends more on control than it gains by moving, and neither the stacked level nor the
      behaviour arm can be expected to profit from it, so the comparison would test the budget, not the claim.
      It reads the stochastic policy's return, the mode in which both arms use the low level (the behaviour
      arm samples it; the stacked level, started as the identity, feeds it a sampled latent), not the curve's
      best-of-100-by-Q return. Checked on Ant, the task every budget runs (the paper budget's Humanoid is not
      checked by it).
amendments:
  - date: "2026-12-16"
    what: >-
      Control low-level-is-competent added; an unaided fresh one-level arm (fresh) and the comparison behaviour
      vs fresh added, reported, not judged; every LSP run also reports its stochastic policy's final return
      (final_return_stochastic) beside the curve's best-of-100-by-Q one.
    why: >-
      An audit found the first reduced result ("contradicted") mostly a matter of budget: the low level had
      learned little in 50k steps (final return 214), and the behaviour arm's -166 sat below an unaided fresh
      LSP of equal length, which no rule looked at. Those results were seen; the rules are unchanged.
  - date: "2026-12-16"
    what: >-
      contradicted_if gained `and probability_of_improvement.ci_low < 0.4` (it was `ci_high < 0.5` alone).
    why: >-
      The two rules could both hold (an interval inside [0.4, 0.5)); `harness validate` now refuses rules that can hold together. An interval wholly inside [0.4, 0.5) is now 'not meaningfully worse' (supported), as the rationale's 0.1 margin says. The first reduced result (contradicted) had been seen; the audit's other findings on this claim (budget, controls) are not addressed by this change.
deviations:
  - "Gymnasium v5 Ant and Humanoid on mujoco>=3 with the torso's x, y in the observation, not rllab's Ant and Humanoid (different observations, contact forces and rewards; see the task notes)."
  - "The LSP is trained with the harness's SAC (twin clipped critics, no V network, learned temperature, Haarnoja et al. 2018b); the authors' code used SAC v1 (a V network) with a fixed reward scale (Ant 10, Humanoid 3). Network sizes, batch 128, tau 0.01 and learning rate are the code's (harness/spec/hyperparameters/lsp.py::LSPHyperparameters)."
  - "The stacked level uses the code's high-level settings (no squashing, normal action prior, temperature 1/3 = reward scale 3) and starts as the identity (Sec. 3.3); the report does not say whether its stacked level was initialized so."
  - "Arms' curves start at their own step 0 (the figure pretrained_then_arms shifts them by the pretraining steps, as the report's Fig. 8); the continued arm keeps the pretraining replay, optimizers and temperature."
  - "The behaviour policy acts stochastically (h drawn each step), as it did in training; the report does not say which mode it used."
  - "The behaviour arm's fresh learner has no uniform-random phase: the behaviour episodes replace it (harness/algorithms/off_policy.py), so during the behaviour phase the other half of its episodes are its own untrained policy's, and it never sees the pretraining run's random start steps. The report does not say whether its fresh learner had one."
  - "Evaluation: the best of 100 sampled actions by the critics (the code's deterministic mode), 5-10 episodes every 5k-10k steps; the code evaluated 1 episode per 1000-step epoch."
  - "reduced budget: Ant only, 3 seeds, 50k + 50k steps (about 2-3% of the report's)."
