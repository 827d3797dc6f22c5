"""Seed-stacked agents: Dueling DQN and Monte-Carlo REINFORCE."""
