"""The ground floor every stage stands on: errors, io, transforms, the camera model, the robot,
the batched Nelder–Mead and the figure writer. Nothing here imports a stage."""
