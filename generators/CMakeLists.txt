# The robot-log simulator, the dataset builder and the model-header exporter land here.
