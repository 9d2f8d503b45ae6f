"""Opens an sphfdem snapshots.xdmf with ParaView's own XDMF reader and checks what a user would
see: every time step, the mesh, and the named arrays. Run by ctest when pvpython is installed:
    pvpython open_xdmf.py SNAPSHOTS.xdmf NODES CELLS STEPS ARRAY [ARRAY ...]
"""
import sys

from paraview.simple import XDMFReader, servermanager

path, nodes, cells, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
wanted = sys.argv[5:]
reader = XDMFReader(FileNames=[path])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
assert len(times) == steps, f"{len(times)} time steps, expected {steps}"
reader.UpdatePipeline(times[-1])
data = servermanager.Fetch(reader)
assert data.GetNumberOfPoints() == nodes, f"{data.GetNumberOfPoints()} points, expected {nodes}"
assert data.GetNumberOfCells() == cells, f"{data.GetNumberOfCells()} cells, expected {cells}"
arrays = [data.GetPointData().GetArrayName(i) for i in range(data.GetPointData().GetNumberOfArrays())]
arrays += [data.GetCellData().GetArrayName(i) for i in range(data.GetCellData().GetNumberOfArrays())]
missing = [a for a in wanted if a not in arrays]
assert not missing, f"arrays {missing} missing; ParaView sees {arrays}"
print(f"ParaView read {len(times)} steps, {nodes} points, {cells} cells, arrays {arrays}")
