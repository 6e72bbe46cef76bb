# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/cellcal_test_Gv4UbO/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.0834888192839562, -0.0006740642850494081, -0.0012884872584687358], quaternion_wxyz: [0.9999963258526511, -0.001059075598913487, -0.001323741368506574, 0.002115265672173423]},
      sigma_rotation_deg: [0.1168390757680157, 0.10821219529695818, 0.010284892468421717], sigma_translation_mm: [0.08558693313783963, 0.04181179532693806, 0.6231868057031559],
      covariance: [4.158444992125496e-06, 1.7676513729847538e-07, 2.4704837227033936e-07, 3.4723585534972474e-08, -2.8671469499332943e-08, -3.0298629710177387e-07, 1.767651372984756e-07, 3.5670331912648847e-06, 1.2392600936959218e-08, 3.4801094254527675e-08, 8.930130903964975e-10, -1.1212702846320201e-07, 2.470483722703393e-07, 1.2392600936959187e-08, 3.2222130034145735e-08, 3.4741180883816074e-09, -1.4666064441387492e-09, -2.6233691322063912e-08, 3.4723585534972414e-08, 3.480109425452761e-08, 3.474118088381599e-09, 7.325123123941032e-09, -1.2437116001945756e-09, -4.1095100121322816e-08, -2.8671469499332937e-08, 8.930130903964998e-10, -1.4666064441387474e-09, -1.2437116001945747e-09, 1.7482262284617592e-09, 1.1474528216079622e-08, -3.0298629710177387e-07, -1.1212702846320226e-07, -2.6233691322063926e-08, -4.1095100121322717e-08, 1.1474528216079617e-08, 3.883617948025029e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 8.869925e-15 <= 1.000000e-12"
  initial_cost: 715.0951453011197
  final_cost: 1332.9797776905648
  iterations: 40
  rounds: 10
  seconds: 0.053485113
  residuals: 2750
  sigma0: 0.9999924147088779
  parameters: 84
  linear_solver: SPARSE_SCHUR
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.132120355759, fy_px: 534.1867268699804, cx_px: 342.8440752558982, cy_px: 233.7187281393397, distortion: [-0.27588115545958625, 0.004848517875324608, 0.0012515759213892316, 1.5215763035313015e-05, 0.18014028228690143], sigma: {source: declared, fx_px: 0.626648459791163, fy_px: 0.6361849278121664, cx_px: 0.5807935226449842, cy_px: 0.6451001215959619, distortion: [0.006786437386310653, 0.05204184884138408, 0.000143707139436461, 0.0001759392016953995, 0.11143519326001712]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328596125, fy_px: 540.321790489784, cx_px: 329.09844088401417, cy_px: 246.12868727617393, distortion: [-0.29377912308442095, 0.14579561490602413, -0.0006669542115490004, 0.0006708939828046994, -0.07008823766269487], sigma: {source: declared, fx_px: 0.9273639003431436, fy_px: 0.8814863691489913, cx_px: 0.8785999273894481, cy_px: 0.9151326734306249, distortion: [0.005427719007784575, 0.02476704618712816, 0.00017163580459724333, 0.0004004927303051022, 0.035721319637303434]}}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321863077406, max_radius: 0.6616250240904639}
  right: {cells_seen: 29, cells: 40, min_radius: 0.031023701379470154, max_radius: 0.8087748929770715}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.14741602716611465}
  per_camera:
    left: {points: 687, rms_px: 0.14001413954069714}
    right: {points: 688, rms_px: 0.15445361286016082}
  per_target:
    chess: {points: 1375, rms_px: 0.14741602716611465}
  per_snapshot:
    1: {points: 106, rms_px: 0.1471530250244064}
    2: {points: 96, rms_px: 0.15265703473875084}
    3: {points: 108, rms_px: 0.15207319336878417}
    4: {points: 108, rms_px: 0.14913999287555144}
    5: {points: 105, rms_px: 0.14010138025508198}
    6: {points: 108, rms_px: 0.1442130034345994}
    7: {points: 105, rms_px: 0.1429577282803844}
    8: {points: 107, rms_px: 0.19445695357030074}
    9: {points: 105, rms_px: 0.14283854117232722}
    11: {points: 108, rms_px: 0.1195064706851425}
    12: {points: 108, rms_px: 0.15132277561477986}
    13: {points: 103, rms_px: 0.14877832396413654}
    14: {points: 108, rms_px: 0.11831025403760434}
noise:
  mode: estimated
  variance_iterations: 8
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.1423264771700421, used: 0.1423264771700421, agrees_with_declared: false, sigma_of_estimate: 0.0027761015949851016, redundancy: 1329.716703939594, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.14856656518710448, used: 0.14856656518710448, agrees_with_declared: false, sigma_of_estimate: 0.0028906040108533943, redundancy: 1336.2832960604062, residuals: 1376, estimable: true, oblique_px: 0.05891095660846341, frame_px: 0}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.8216210629350396}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.750180859169241}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.213021985242059}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6088896090530005}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.184217556623855}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.269726548464791}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7109019773009733}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.303692005315475}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.248085252726417}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.4537198422891144}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.229268514148794}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.5067775756041883}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.14077918369277}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.348903657905044}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 2.014722548361978}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.3937294336260218}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.5622248534946026}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.1863487283517458}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.079742501385329}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.5405163563365554}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.714807177563797}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.741181599422423}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.3474018785847255}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.493771380332134}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.053076870996634}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.8891669505462303}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.7945979771843296}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.1768480436868645}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.8456358933433568}
drop_influence:
  all_shift_sigmas: 0.2760079088766455
  all_moved: "camera/right.rz"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.12986713118615037, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.17441743063150558, moved: "camera/right.tz", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.3298748815032863, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.13337790351468987, moved: "camera/right.tz", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.16914895860266907, moved: "camera/right.tz", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.1485123530419287, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.20883351050760277, moved: "camera/right.ty", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.11153991706435404, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.07405447374779409, moved: "camera/right.rz", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.036571395785654694, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
uncertainty:
  variance_factor: 0.9999848294752924
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.005120367
  strong_correlations: []
  learned_noise: []
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9924185377330177, rotation_share: 0.9964472657669216}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.142 px, 0.5x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.149 px, 0.5x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
    - {severity: "note", finding: "camera/right: its translation along (0.11, -0.03, -0.99) in world is 17 times less certain than across it (sigma 0.627 mm)", advice: "add views that constrain it"}
