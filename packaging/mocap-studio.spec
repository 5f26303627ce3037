# PyInstaller spec: the one-folder application dist/mocap-studio/ (run through packaging/build.sh).
#
# What the hooks do not find on their own, and why it is listed here:
# - mocap_studio's sub-commands and GUI views are imported by name (importlib), so every
#   submodule is collected.
# - pyvista >= 0.48 resolves VTK classes lazily through importlib, so the VTK modules the review
#   viewer loads are named (the list was read off `python -X importtime` over a smoke run), plus
#   the modules whose import registers OpenGL/FreeType/interactor overrides in VTK's object factory.
# - numba's kernels keep their .py sources beside them (module_collection_mode "py"): numba's
#   cache locators need a source file on disk, and the cache folder is keyed on their hash
#   (mocap_studio/frozen.py, run by the runtime hook before numba is imported).
# numba/llvmlite (llvmlite's shared library), imageio_ffmpeg (its ffmpeg binary), matplotlib
# (mpl-data), PySide6 (platform, image-format and xcb-GL plugins) are handled by the hooks in
# PyInstaller and pyinstaller-hooks-contrib.

from pathlib import Path

from PyInstaller.utils.hooks import collect_data_files, collect_submodules

REPO = Path(SPECPATH).resolve().parent  # noqa: F821 - SPECPATH is defined by PyInstaller

VTK_MODULES = [
    # loaded by the review viewer and the video renderer
    "vtkCommonCore", "vtkCommonDataModel", "vtkCommonExecutionModel", "vtkCommonMath",
    "vtkCommonMisc", "vtkCommonSystem", "vtkCommonTransforms", "vtkFiltersCore",
    "vtkFiltersGeneral", "vtkFiltersGeometry", "vtkFiltersPython", "vtkFiltersSources",
    "vtkIOCore", "vtkIOImage", "vtkImagingCore", "vtkImagingMath", "vtkImagingSources",
    "vtkInteractionWidgets", "vtkParallelCore", "vtkRenderingContext2D", "vtkRenderingCore",
    "vtkRenderingFreeType", "vtkRenderingHyperTreeGrid", "vtkRenderingLabel",
    "vtkRenderingOpenGL2", "vtkRenderingUI", "vtkViewsCore",
    # loaded by pyvista's text, label and point-label actors (tests/test_packaging.py probes them)
    "vtkChartsCore", "vtkCommonColor", "vtkPythonContext2D", "vtkRenderingMatplotlib",
    "vtkRenderingVolume", "vtkViewsContext2D",
    # object-factory overrides a render window needs (text, interaction, 2D context, annotation)
    "vtkInteractionStyle", "vtkRenderingAnnotation", "vtkRenderingContextOpenGL2",
    "vtkRenderingVolumeOpenGL2",
]

hidden_imports = (
    collect_submodules("mocap_studio")
    + [f"vtkmodules.{name}" for name in VTK_MODULES]
    + collect_submodules("vtkmodules.util")
    + collect_submodules("vtkmodules.numpy_interface")
    + ["vtkmodules.qt", "vtkmodules.qt.QVTKRenderWindowInteractor"]
    + collect_submodules("pyvistaqt")
    + ["matplotlib.backends.backend_agg"]
)

# Not used by the application; several are installed beside it for tests or by other packages
# and would otherwise be pulled in through optional imports, adding hundreds of MB.
EXCLUDES = [
    # VTK's all-in-one modules: pyvista names `vtk` only for type checkers, yet PyInstaller
    # follows the import and would collect all ~150 VTK libraries (550 MB instead of the ~30 used)
    "vtk", "vtkmodules.all",
    "tkinter", "_tkinter", "matplotlib.backends._backend_tk", "matplotlib.backends.backend_tkagg",
    "IPython", "ipykernel", "jupyter_client", "notebook", "pytest", "_pytest", "hypothesis",
    "pandas", "statsmodels", "sklearn", "tslearn", "dtaidistance", "dtw", "bvh", "sympy",
    "torch", "tensorflow", "trame", "trame_client", "trame_server", "trame_vtk", "trame_vuetify",
    "PyQt5", "PyQt6", "PySide2", "wx", "gi", "coverage", "paramiko",
    "PySide6.QtWebEngineCore", "PySide6.QtWebEngineWidgets", "PySide6.QtWebEngineQuick",
    "PySide6.QtWebChannel", "PySide6.QtWebSockets", "PySide6.QtWebView", "PySide6.QtPdf",
    "PySide6.QtPdfWidgets", "PySide6.Qt3DCore", "PySide6.Qt3DRender", "PySide6.Qt3DInput",
    "PySide6.Qt3DLogic", "PySide6.Qt3DExtras", "PySide6.Qt3DAnimation", "PySide6.QtQuick",
    "PySide6.QtQuick3D", "PySide6.QtQuickWidgets", "PySide6.QtQuickControls2", "PySide6.QtQml",
    "PySide6.QtMultimedia", "PySide6.QtMultimediaWidgets", "PySide6.QtCharts",
    "PySide6.QtDataVisualization", "PySide6.QtGraphs", "PySide6.QtGraphsWidgets",
    "PySide6.QtBluetooth", "PySide6.QtNfc", "PySide6.QtPositioning", "PySide6.QtLocation",
    "PySide6.QtSensors", "PySide6.QtSerialPort", "PySide6.QtSerialBus", "PySide6.QtSql",
    "PySide6.QtDesigner", "PySide6.QtHelp", "PySide6.QtUiTools", "PySide6.QtRemoteObjects",
    "PySide6.QtScxml", "PySide6.QtStateMachine", "PySide6.QtTextToSpeech", "PySide6.QtHttpServer",
    "PySide6.QtNetworkAuth", "PySide6.QtSpatialAudio", "PySide6.QtConcurrent",
]

# the window icon (mocap_studio/gui/app.py looks for mocap_studio/resources/icon.png)
datas = collect_data_files("mocap_studio", includes=["resources/*"])

analysis = Analysis(  # noqa: F821
    [str(REPO / "packaging" / "entry_point.py")],
    pathex=[str(REPO)],
    binaries=[],
    datas=datas,
    hiddenimports=hidden_imports,
    hookspath=[],
    hooksconfig={},
    runtime_hooks=[str(REPO / "packaging" / "rthook_numba_cache.py")],
    excludes=EXCLUDES,
    module_collection_mode={"mocap_studio.kernels": "py"},
    noarchive=False,
    optimize=0,
)
pyz = PYZ(analysis.pure)  # noqa: F821
executable = EXE(  # noqa: F821
    pyz,
    analysis.scripts,
    [],
    exclude_binaries=True,
    name="mocap-studio",
    debug=False,
    bootloader_ignore_signals=False,
    strip=False,
    upx=False,
    console=True,
)
collected = COLLECT(  # noqa: F821
    executable,
    analysis.binaries,
    analysis.datas,
    strip=False,
    upx=False,
    name="mocap-studio",
)
