"""Evolution of genotypes (issue 5, docs/DESIGN.md §5): genomes and their operators,
fitness terms, the generation loop with JSON checkpoints, and evaluation maps."""
