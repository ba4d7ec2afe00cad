# The software of every rule, for `snakemake --use-conda` (the rules call `python -m harness`, which runs the
# harness package from the repository root, so this environment needs only its dependencies).
# It mirrors pyproject.toml's dependencies; tests/test_workflow.py keeps the two lists equal.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - torch>=2.3
      - gymnasium[mujoco]>=1.0
      - mujoco>=3
      - rliable==1.2.0
      - arch>=7.2,<8
      - pandas>=2.2,<3
      - numpy>=1.26
      - scipy>=1.11
      - matplotlib>=3.8
      - seaborn>=0.13
      - snakemake>=9
      - pydantic>=2.7
      - pyyaml>=6
      - jinja2>=3.1
      - weasyprint>=60
      - stable-baselines3>=2.3
      - tqdm>=4.66
