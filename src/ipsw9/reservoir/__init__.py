"""Chapter 5: seismic prediction of reservoir parameters (Hampson-Russell's problem).

Predict a well log (velocity) from seismic attributes and judge every method by
leave-one-well-out cross-validation, with hyperparameters tuned inside the training wells.
The estimators live in :mod:`ipsw9.reservoir.models`, the validation protocol in
:mod:`ipsw9.reservoir.validation`; the package itself imports nothing, so a step that needs
neither (the summary, the claims) does not pay for scikit-learn at start-up.
"""
