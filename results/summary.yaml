# The README's results summary, one row per experiment: `python -m analysis.summary results/summary.yaml --readme
# README.md` writes it into the README's Results (tests/test_analysis_summary.py checks that it is current). A {FILE|COLUMN=VALUE|...|COLUMN} field is the number a
# committed report holds (analysis/summary.py); the words around it are herlab's reading of its own runs, and each
# row links the folder whose README holds the per-cell tables. Claims are quoted with their conditions.
columns: [experiment, question, the paper's or seed's claim (its conditions), herlab's finding (its budget), verdict]
rows:
  - experiment: "[HER vs DDPG](her_vs_ddpg/README.md)"
    question: does hindsight relabeling make DDPG learn the Fetch tasks from sparse rewards?
    the paper's or seed's claim (its conditions): >-
      HER paper, Figure 3 (8 workers, 200 epochs): DDPG alone solves none of Push, Slide and PickAndPlace, DDPG +
      HER all three. Seed 004 (8 workers, Reach 1): Reach "learned in a epoch"; DDPG alone "barely learn[s]
      nothing" at first.
    herlab's finding (its budget): >-
      FetchReach (1 worker, 10 epochs, final policy over 50 episodes, 3 seeds): HER
      {her_vs_ddpg/report/results.csv|env=fetch_reach|variant=buffer=her|mean} from the first epoch, DDPG alone
      {her_vs_ddpg/report/results.csv|env=fetch_reach|variant=buffer=uniform|mean}: Reach needs no HER. FetchPush
      (8 workers, 30 epochs, final policy over 50 episodes, 3 seeds): HER
      {her_vs_ddpg/report/results.csv|env=fetch_push|variant=buffer=her|mean}, DDPG alone
      {her_vs_ddpg/report/results.csv|env=fetch_push|variant=buffer=uniform|mean} (chance 0.067). PickAndPlace
      and Slide (50 epochs) are queued in float32 (results/STATUS.md).
    verdict: "not yet (Reach agrees with seed 004, Push with the paper; PickAndPlace and Slide queued)"
  - experiment: "[goal strategies](strategies/README.md)"
    question: "which relabeled goals work best: final, future, episode or random?"
    the paper's or seed's claim (its conditions): >-
      HER paper, Figure 6 (pushing, 8 workers, 200 epochs; highest and average success over training): future
      with k = 4 or 8 best; every strategy but random solves pushing.
    herlab's finding (its budget): >-
      FetchPush, 8 workers, 30 epochs, final policy over 50 episodes, 5 of 12 runs so far: future (3 seeds)
      {strategies/report/results.csv|env=fetch_push|variant=strategy=future|mean}, final (seed 0)
      {strategies/report/results.csv|env=fetch_push|variant=strategy=final|mean}, episode (seed 0)
      {strategies/report/results.csv|env=fetch_push|variant=strategy=episode|mean}; random and the other seeds
      running or queued (results/STATUS.md).
    verdict: "not yet (final and episode solve pushing, as the paper has it; no ranking yet)"
  - experiment: "[k](old_code/k/README.md)"
    question: how many relabeled goals per real one?
    the paper's or seed's claim (its conditions): >-
      HER paper, Figure 6 (pushing, future, 8 workers, 200 epochs): k = 4 or 8 best, above 8 worse; pushing
      solved whatever k.
    herlab's finding (its budget): >-
      Only old-code runs (10 epochs, before issue 34) so far; the 30-epoch runs on today's code are queued in
      float32 (results/STATUS.md).
    verdict: not yet
  - experiment: "[shaped reward](old_code/shaped/README.md)"
    question: does a shaped reward help, with or without HER?
    the paper's or seed's claim (its conditions): >-
      HER paper, Figure 5 (8 workers, 200 epochs): with a shaped reward both DDPG and DDPG + HER fail on every
      task.
    herlab's finding (its budget): >-
      Only old-code runs (10 epochs, before issue 34) so far; the 30-epoch runs on today's code are queued in
      float32 (results/STATUS.md).
    verdict: not yet
  - experiment: "[bit flipping](bit_flipping/README.md)"
    question: plain replay against HER as the number of bits grows
    the paper's or seed's claim (its conditions): >-
      HER paper, Figure 1 (DQN, herlab's reading of the figure): DQN alone fails beyond about 13 bits, DQN + HER
      solves every n up to 50.
    herlab's finding (its budget): >-
      DQN, 8 workers, 50 epochs, 3 seeds (old code: DQN's update is today's, its normalizer's start and the
      workers' replay are not): plain replay
      {bit_flipping/report/final_vs_env_n_bits.csv|series=buffer=uniform, env.fixed_goal=False|value=10.0|mean}
      at 10 bits,
      {bit_flipping/report/final_vs_env_n_bits.csv|series=buffer=uniform, env.fixed_goal=False|value=20.0|mean}
      from 20; HER
      {bit_flipping/report/final_vs_env_n_bits.csv|series=buffer=her, env.fixed_goal=False|value=50.0|mean}
      at 50 bits.
    verdict: agrees
  - experiment: "[one goal](single_goal/README.md)"
    question: does HER help when every episode has the same goal?
    the paper's or seed's claim (its conditions): >-
      herlab's own question: the HER paper's Figure 4 asks it of DDPG on the Fetch tasks (HER helps even then).
    herlab's finding (its budget): >-
      DQN bit flipping, one goal, 8 workers, 50 epochs, 3 seeds (code before issue 34): plain replay
      {single_goal/report/results.csv|variant=buffer=uniform, env.n_bits=20|mean} at 20 and 30 bits, HER
      {single_goal/report/results.csv|variant=buffer=her, env.n_bits=30|mean} at 30.
    verdict: "agrees (with the paper's Fetch finding, on bit flipping)"
  - experiment: "[PER and HER, Table 1](per_vs_her_200/README.md)"
    question: does prioritized replay help HER?
    the paper's or seed's claim (its conditions): >-
      Seed 002, Table 1 (final policy over 50 episodes, 200 epochs, gym v1 tasks; runs per cell not given):
      FetchSlide HER 0.315, HER+PER 0.426; FetchPickAndPlace 0.776 and 0.778; PER helps on both.
    herlab's finding (its budget): >-
      The same budget and measure, 1 worker, 3 seeds: FetchSlide HER
      {per_vs_her_200/report/reference.csv|env=fetch_slide|variant=buffer=her, seeding=shared|mean}, HER+PER
      {per_vs_her_200/report/reference.csv|env=fetch_slide|variant=buffer=per, seeding=shared|mean} (Table 1's
      values below herlab's ranges); FetchPickAndPlace
      {per_vs_her_200/report/reference.csv|env=fetch_pick_and_place|variant=buffer=her, seeding=shared|mean} and
      {per_vs_her_200/report/reference.csv|env=fetch_pick_and_place|variant=buffer=per, seeding=shared|mean}
      (inside). PER ahead on PickAndPlace, level on Slide.
    verdict: "differs on FetchSlide; agrees on FetchPickAndPlace"
  - experiment: "[HER, PER and HGR](hgr/README.md)"
    question: does hindsight goal ranking beat HER and PER?
    the paper's or seed's claim (its conditions): >-
      Seed 001 (the authors' 300 and 500 epochs, 1 worker): HGR "significantly reduces training time and the
      amount of collected experience".
    herlab's finding (its budget): >-
      Push and PickAndPlace at 50 epochs (1/6 and 1/10 of theirs), 3 seeds, code before issue 34: no pair told
      apart, P(HGR > HER) over both
      {hgr/report/probability_of_improvement_ci.csv|env=all envs|variant_x=buffer=hgr|variant_y=buffer=her|p_x_better}.
    verdict: not yet (short budget, old code)
  - experiment: "[noise and algorithm](noise_algo/README.md)"
    question: Gaussian or Ornstein–Uhlenbeck noise, DDPG or TD3?
    the paper's or seed's claim (its conditions): >-
      Seed 002 experiments with both noises and gives no result; TD3 is herlab's addition.
    herlab's finding (its budget): >-
      FetchSlide, 50 epochs, 1 worker, code before issue 34: with DDPG Gaussian beats OU (P =
      {noise_algo/report/probability_of_improvement_ci.csv|variant_x=algo=ddpg, noise=gaussian|variant_y=algo=ddpg, noise=ou|p_x_better}),
      with TD3 the noises tie (P =
      {noise_algo/report/probability_of_improvement_ci.csv|variant_x=algo=td3, noise=gaussian|variant_y=algo=td3, noise=ou|p_x_better},
      5 seeds).
    verdict: no claim
  - experiment: "[bfloat16 against float32](precision_check/registered/README.md)"
    question: does herlab's native bfloat16 learn as float32 does (8-worker FetchPush)?
    the paper's or seed's claim (its conditions): >-
      herlab's own test, registered before its runs (benchmarks/README.md): equal when the 95% interval of the
      difference in mean success lies inside ±0.05 and the median epochs to 0.5 and 0.9 differ by at most 1.
    herlab's finding (its budget): >-
      15 epochs, 8 workers, 10 seeds an arm (seeds 5-9 added by the rule): D = −0.005, interval [−0.054,
      +0.050], not inside ±0.05; the medians of epochs to 0.5 and 0.9 within 1 (verdict.md). No difference
      shown, equality not shown: the presets stay float32.
    verdict: "differs (not shown equal: the presets stay float32)"
