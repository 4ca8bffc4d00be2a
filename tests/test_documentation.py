"""documentation/index.html in each FMU (issue 8 item 8): the model, every variable of
the modelDescription, and a plot of the two gaits made from that FMU."""
import re
import zipfile
from html import unescape

import pytest
from fmpy import read_model_description


@pytest.fixture(params=["fmi2", "fmi3"])
def fmu_file(request, fmu_path, fmu3_path):
    return fmu_path if request.param == "fmi2" else fmu3_path


@pytest.fixture
def payload_fmu_path(fmu_path):
    path = fmu_path.with_name("TowedPayload.fmu")
    if not path.exists():
        pytest.fail(f"{path} is missing: run `make fmu`")
    return path


def _page(fmu):
    with zipfile.ZipFile(fmu) as z:
        return z.read("documentation/index.html").decode()


def test_page_lists_every_variable_of_the_model_description(fmu_file):
    text = _page(fmu_file)
    rows = re.findall(r"<tr><td>(.*?)</td><td>(.*?)</td>", text)
    md = read_model_description(str(fmu_file))
    names = [unescape(n) for n, _ in rows]
    for v in md.modelVariables:
        shown = v.name + (f"[{', '.join(str(d.start) for d in v.dimensions)}]" if v.dimensions else "")
        assert shown in names, v.name
    assert len(names) == len(md.modelVariables)          # nothing else, nothing twice
    assert f"FMI {md.fmiVersion}" in text and md.modelName in text


def test_page_plots_two_different_gaits(fmu_file):
    """Both curves come from simulating this FMU; the optimal gait's phase must reach it
    (an FMI 3 array element dropped by name would draw the same curve twice)."""
    text = _page(fmu_file)
    speeds = [float(x) for x in re.findall(r"X\(30 s\) = ([-0-9.]+) m", text)]
    assert len(speeds) == 2 and speeds[1] > 2 * speeds[0] > 0
    assert text.count("<polyline") == 2


def test_payload_page_lists_every_variable(payload_fmu_path):
    text = _page(payload_fmu_path)
    names = [unescape(n) for n in re.findall(r"<tr><td>(.*?)</td>", text)]
    assert sorted(names) == sorted(v.name for v in read_model_description(str(payload_fmu_path)).modelVariables)
    assert "<polyline" in text and re.search(r"stuck \d+% of the time", text)
