"""A reproducibility harness for published reinforcement-learning claims."""

__version__ = "0.1.0"
