"""Ready-made systems: the paper's applications and demonstrations."""
