"""OpenSim 4.6's PolynomialPathFitter on a model, run in its own process (opensim's bundled
libcasadi and the casadi wheel cannot share one): fits every muscle's path along a straight
sweep of the model's free coordinates (from 20 % to 80 % of their ranges, 21 frames) and writes
the model with those FunctionBasedPaths, so brachium can be checked reading OpenSim's own fits.

    python bench/opensim_path_fitter_worker.py MODEL.osim OUT_FOLDER OUT_MODEL.osim [ORDER]
"""

import sys

import numpy as np
import opensim as osim


def main(model_path, folder, target, order="4"):
    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    model.initSystem()
    coordinates = [c for c in (model.getCoordinateSet().get(i)
                               for i in range(model.getCoordinateSet().getSize()))
                   if not c.get_locked()]
    table = osim.TimeSeriesTable()
    labels = osim.StdVectorString()
    for c in coordinates:
        labels.append(f"{c.getAbsolutePathString()}/value")
    table.setColumnLabels(labels)
    for t in np.linspace(0.0, 1.0, 21):
        share = 0.2 + 0.6 * t
        table.appendRow(float(t), osim.RowVector(
            [c.getRangeMin() + share * (c.getRangeMax() - c.getRangeMin()) for c in coordinates]))
    table.addTableMetaDataString("inDegrees", "no")
    fitter = osim.PolynomialPathFitter()
    fitter.setModel(osim.ModelProcessor(model))
    fitter.setCoordinateValues(osim.TableProcessor(table))
    fitter.setOutputDirectory(folder)
    fitter.setMaximumPolynomialOrder(int(order))
    fitter.setNumSamplesPerFrame(20)
    fitter.setNumParallelThreads(1)
    fitter.run()
    processor = osim.ModelProcessor(model_path)
    processor.append(osim.ModOpReplacePathsWithFunctionBasedPaths(
        f"{folder}/{model.getName()}_FunctionBasedPathSet.xml"))
    fitted = processor.process()
    fitted.initSystem()
    fitted.printToXML(target)


if __name__ == "__main__":
    main(*sys.argv[1:])
