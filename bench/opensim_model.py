"""Shared set-up of the OpenSim workers (run in their own processes, see their docstrings)."""

import opensim as osim


def open_model(model_path, log: str = "error"):
    """(model, initial state, all coordinates, all muscles): assembly accuracy 1e-12, so coupled
    coordinates follow their independents closely enough for finite differences."""
    osim.Logger.setLevelString(log)
    model = osim.Model(str(model_path))
    model.set_assembly_accuracy(1e-12)
    state = model.initSystem()
    coord_set = model.getCoordinateSet()
    coordinates = [coord_set.get(i) for i in range(coord_set.getSize())]
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    return model, state, coordinates, muscles
