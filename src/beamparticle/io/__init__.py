"""Writing results: run directories, CSV and JSON tables, VTU files, figures."""

from beamparticle.io.rundir import RunDirectory, write_atomically
from beamparticle.io.summary import jsonable, write_json
from beamparticle.io.tables import read_csv, write_csv

__all__ = ["RunDirectory", "jsonable", "write_json", "write_csv", "read_csv", "write_atomically"]
