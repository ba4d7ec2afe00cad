# LSP claim D (the LSP report's Sec. 4.1, Figs. 4-5): a one-level latent space policy
# trained on an Ant rewarded for speed in any direction learns to run, but always the same way. Each trained
# policy is rolled out in three latent sampling modes; circular statistics of the headings decide.
schema_version: 1
id: ant-skill-diversity
title: The low-level LSP skill on the any-direction Ant moves in one fixed direction
question: "Does the any-direction Ant's low-level LSP always move one way?"
source:
  document: 002_919fce176658d398.txt
  reference: >-
    The LSP report (10-708 Final Report, Investigating Max-Entropy Latent-Space Policies for HRL), Sec. 4.1,
    Figs. 4-5
  statement: >-
    "We find that the agent has successfully learned to attain high velocites. However, it only moves in a
    certain fixed direction. On repeated rollouts of the policy with varying random seed, the agent
    consistently proceeds to move in the left or bottom-left direction. This shows that low-level policies are
    not learning diverse behaviors as we would have expected." Tested here: for each trained policy, rollouts
    with the latent fixed per episode (the behaviours a higher level can choose between) share one heading.
paper_result:
  summary: >-
    Figures only: Fig. 4 shows rollouts that all head left / bottom-left; Fig. 5 a training curve reaching
    high speed. One trained policy is shown; the number of rollouts and seeds is not stated.
experiment:
  kind: rl
  tasks: [AntAnyDirection-v5]
  conditions:
    lsp:
      algorithm: lsp
      label: LSP (one level)
      notes: The authors' low-level LSP with the harness's SAC and its learned temperature (see deviations).
    lsp-code-alpha:
      algorithm: lsp
      label: LSP (one level, α = 0.1)
      hyperparameters:
        alpha: 0.1
      notes: >-
        The declared alternative: the code's fixed temperature, its reward scale 10 for the multi-direction
        ant (haarnoja/sac@b23478e examples/mujoco_all_sac_real_nvp.py:114 sweeps scale_reward 3 and 10, a
        temperature of 1/3 or 0.1). Run at the paper budget beside the learned one, reported, not judged.
metric:
  name: final_return
  last_evals: 3
budgets:
  smoke:
    seeds: 1
    steps: 600
    eval_every: 200
    eval_episodes: 1
    analysis_episodes: 2
    overrides:
      lsp: {start_steps: 200, update_after: 200}
    notes: "Plumbing only: 600 steps, 2 rollouts per sampling mode."
  reduced:
    descriptive: true  # a rule cannot decide at this design (harness validate says which and why)
    conditions: [lsp]
    seeds: 5
    steps: 100000
    eval_every: 10000
    eval_episodes: 5
    analysis_episodes: 30
    notes: >-
      The protocol's 5 training seeds and 30 rollouts per mode, each trained for 100k steps (the code: 1M).
      Measured in the committed manifests: 34-64 min per run (26-49 env steps/s, the cores shared), so the
      code's 1M steps would take about 7.5 CPU-hours per seed, 38 for 5 seeds. A policy that has not learned to
      move fails the control low-level-is-competent.
  paper:
    seeds: 6
    steps: 1000000
    eval_every: 10000
    eval_episodes: 10
    analysis_episodes: 50
    notes: "1M steps: the code's multi-direction ant (1001 epochs of 1000 steps); 6 seeds (the fewest at which the rules' 95% order-statistic interval exists; the amendment of 2026-12-22) and 50 rollouts per mode."
verdict:
  supported_if: "median_exact.mean_resultant_length_fixed.lsp.antanydirection-v5.ci_low >= 0.9"
  contradicted_if: "median_exact.mean_resultant_length_fixed.lsp.antanydirection-v5.ci_high <= 0.3"
  rationale: >-
    Per training seed, the fixed-latent rollouts' headings have a mean resultant length R-bar (1: one heading,
    about 0.16 for uniform headings at N = 30). "One fixed direction" is R-bar >= 0.9, at which the Rayleigh
    test's p is below the protocol's 1e-3 whenever at least 8 of the 30 rollouts moved. The rules read the median R-bar over training seeds with its exact
    95% order-statistic interval: supported when the interval lies at or above 0.9 (every seed's skill heads
    one way, at 6 seeds), contradicted when it lies at or below 0.3 (diverse skills); otherwise inconclusive.
    The fixed-latent mode decides because a higher level commands the low level through h: the report's
    concern is that the low level offers it no diverse behaviours. The other two modes (h redrawn every step,
    the evaluation action) and the code's fixed temperature (condition lsp-code-alpha) are reported. The
    direction itself is not part of the rule. That the ant has learned to move at all is the control
    low-level-is-competent's, not the rules'.
controls:
  low-level-is-competent:
    kind: adequacy
    rule: mean_distance_fixed.lsp.antanydirection-v5.point >= 10 and moved_fraction_fixed.lsp.antanydirection-v5.point >= 0.5
    rationale: >-
      The report's concern is a low level that "attains high velocities" but only one way; an ant that has not
      yet learned to run has no skills whose diversity could be judged, and the spread headings of its jiggling
      say nothing about the claim. So the fixed-latent rollouts must net at least 10 m per 1000 steps (0.2 m/s)
      and at least half of them must move 1 m (the protocol's "non-trivial progress").
amendments:
  - date: "2026-12-16"
    what: >-
      Control low-level-is-competent added (the rules' distance requirement, and the moved share, as an adequacy
      control).
    why: >-
      An audit found the reduced verdict "inconclusive" where the experiment cannot judge: after 100k steps the
      ant nets 2.0 m per rollout. A failed control says that, and what would settle it, instead of a verdict.
      The first reduced result had been seen.
  - date: "2026-12-16"
    what: >-
      contradicted_if gained `concentrated_fixed.lsp.antanydirection-v5.point < 0.8 and` in front.
    why: >-
      Written out so that `harness validate` can see the rules exclude each other: at least 4 of 5 seeds with R-bar >= 0.9 already rules out a mean R-bar <= 0.3, but the validator reasons about the statistics' order constraints only, not about how one statistic bounds another. No verdict can change.
  - date: "2026-12-13"
    what: >-
      Both rules gained `mean_distance_fixed.lsp.antanydirection-v5.point >= 10` (a learned skill: at least 10 m
      of net displacement per 1000-step rollout); recorded here on 2026-12-18, when the harness began to flag a
      rule changed without an amendment entry.
    why: >-
      In the first reduced run the ant travelled 2 m on average after 100k steps and the headings of its
      jiggling were spread (R-bar 0.23), which the rules without the requirement called "diverse skills"; with
      it that run is inconclusive. The change was disclosed in the rationale but not entered here. That first
      reduced result had been seen.
  - date: "2026-12-22"
    what: >-
      Both rules read the median R-bar over seeds with its exact 95% order-statistic interval (median_exact)
      against 0.9 and 0.3, instead of point means of the per-seed indicators (concentrated_fixed >= 0.8, i.e.
      4 of 5 seeds; mean R-bar <= 0.3); the distance requirement is the control's alone. The paper budget runs
      6 seeds instead of 5 and also the code's fixed temperature (lsp-code-alpha, reported).
    why: >-
      An audit found the rules read point estimates only: a point on its boundary fires wrongly about half the
      time at any number of seeds (harness validate: 62%), so even at the full budget a verdict could print
      only at 5 of 5 or 0 of 5 seeds. The order-statistic interval exists from 6 seeds at 95% (design rate
      1.7%, worst of 5 shapes) and asks for every seed there. The reduced results (not judged: the low level
      nets 2-4 m per rollout after 100k steps) had been seen; the reduced budget still runs 5 seeds, where no
      interval rule can fire, so it stays descriptive.
deviations:
  - "Gymnasium Ant-v5 with the authors' multi-direction reward (speed in any direction, survive 0.05, control 0.005, contact 5e-4) and the torso's x, y observed, not rllab's multi-direction ant (harness/envs/ant_directions.py)."
  - "The LSP is trained with the harness's SAC (twin clipped critics, learned temperature); the code used SAC v1 with a fixed reward scale, 3 or 10 for this ant (a temperature of 1/3 or 0.1, haarnoja/sac@b23478e examples/mujoco_all_sac_real_nvp.py:114). The rules read the learned temperature, whose runs are committed; the code's 0.1 is the declared alternative lsp-code-alpha, run at the paper budget only (the reduced runs' learned temperature falls to 0.006-0.009)."
  - "Headings are of final minus initial torso xy over full 1000-step rollouts on separately seeded envs; rollouts that moved under 1 m are dropped from the angles (their share is reported); the report shows rollouts as pictures."
  - "reduced budget: 100k training steps (10% of the code's 1M)."
  - >-
    The evaluation mode differs from the code's. Here the evaluation action is the best of 100 distinct latent
    samples by Q (the code's n_map_action_candidates, haarnoja/sac@8258e33 sac/policies/latent_space_policy.py:
    29, 158-163). But the code evaluates inside `policy.deterministic()` (sac/algos/base.py:143), which draws one
    latent when it is entered and fixes it (latent_space_policy.py:190-213, `_fixed_h`): its 100 candidates are
    then one action, and every evaluation rollout of that epoch shares one latent, so they head one way whatever
    the skills. That mode is a possible origin of the report's "always one direction"; it is not implemented
    yet (it adds per-run scalars, so the committed runs would have to be rerun to report it).
