# Ablation: Table 3 row 3 with the original's target sync: a copy at every update of every 20th episode (defect 2); compare with params/dqn/acrobot/type1-egreedy-e0.1-lr1e-3.yaml
algorithm: dqn
env: Acrobot-v1
aggregation: mean
policy: epsilon_greedy
epsilon: 0.1
epsilon_min: 1.0e-4
epsilon_decay: 0.99
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4]
target_sync: seed_episodes
label: "Type 1, the seed's target sync"
