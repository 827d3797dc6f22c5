# Ablation: Figure 5's baseline run with the original's reset: env.reset(seed=seed) at every episode (defect 5); compare with params/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3.yaml
algorithm: reinforce
env: CartPole-v1
baseline: true
policy_hidden: 32
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 5.0e-3
episodes: 500
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
reset_seed_every_episode: true
label: "reset with the same seed every episode"
