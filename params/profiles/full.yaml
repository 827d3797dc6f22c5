# The full profile: every params file as written (no overrides).
{}
