# xdmf_check.py OUT.xmf — open an rdsph XDMF file with ParaView (pvpython) and
# print its time steps, point count and arrays (run by tests/run_test.sh when
# pvpython is installed).
import sys
from paraview.simple import XDMFReader, Xdmf3ReaderS, UpdatePipeline, servermanager
path = sys.argv[1]
try:
    r = Xdmf3ReaderS(FileName=[path])
except Exception:
    r = XDMFReader(FileNames=[path])
times = list(r.TimestepValues)
UpdatePipeline(time=times[-1], proxy=r)
d = servermanager.Fetch(r)
print("times", times)
print("points", d.GetNumberOfPoints())
pd = d.GetPointData()
print("arrays", [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())])
a = pd.GetArray("C:A")
print("C:A range", a.GetRange() if a else None)
