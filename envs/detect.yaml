# spotcal detect: spot recognition (thesis 3.1).
# Pins are those of requirements.lock (tests/workflow/test_envs.py checks);
# spotcal itself comes from the checkout (common.smk puts src/ on PYTHONPATH).
name: spotcal-detect
channels: [conda-forge, nodefaults]
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - pandas==3.1.2
      - PyYAML==6.0.4
      - jsonschema==4.26.0
      - fastjsonschema==2.22.3
      - pin==4.1.0
      - opencv-python-headless==5.1.0.95
      - matplotlib==3.11.2
      - scikit-image==0.26.0
