# conda env create -f environment.yml && conda activate texsketch
# The same environment as `pip install -e ".[all]"` (see pyproject.toml).
name: texsketch
channels:
  - conda-forge
dependencies:
  - python=3.11
  - numpy>=2.0
  - scipy>=1.13
  - scikit-image>=0.24
  - pillow>=10.4
  - pandas>=2.2
  - statsmodels>=0.14
  - matplotlib>=3.8
  - dask>=2024.8
  - distributed>=2024.8
  - ipython>=8
  - dask-jobqueue>=0.8
  - jupyterlab>=4
  - ipywidgets>=8
  - ipykernel>=6
  - pytest>=8
  - hypothesis>=6.100
  - ruff>=0.6
  - pip
  - pip:
      # conda-forge's opencv is not the contrib/headless build; onnxruntime, httpcore,
      # nbval and playwright are taken from PyPI for the same versions pip users get
      - opencv-contrib-python-headless>=4.10
      - onnxruntime>=1.18
      - onnx>=1.16
      - httpcore>=1.0
      - nbval>=0.11
      - playwright>=1.45
      - -e .
