# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/cellcal_test_QjYsTv/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08351556803014029, -0.0006724991806368979, -0.0010898501881736603], quaternion_wxyz: [0.9999967383919086, -6.382509540535803e-05, -0.0016170762238164919, 0.001975903942098593]},
      sigma_rotation_deg: [0.16629871335923346, 0.1572862282353563, 0.013098990746070722], sigma_translation_mm: [0.10115306537549736, 0.04564929700586782, 0.7965191966900321],
      covariance: [8.424274573746197e-06, 9.305111411700079e-08, 3.7874612219561087e-07, 9.070200555606946e-09, -5.006206575147256e-08, -1.43408043027478e-07, 9.305111411700085e-08, 7.535917430041552e-06, 1.3027053551570675e-08, 6.105768468616836e-08, 4.225158307411931e-09, -1.6653974567565707e-07, 3.7874612219561076e-07, 1.3027053551570657e-08, 5.22673408880888e-08, 2.3150712555612125e-09, -1.7263777563489449e-09, -1.9059658876267608e-08, 9.070200555606888e-09, 6.105768468616836e-08, 2.315071255561208e-09, 1.0231942634859643e-08, -1.3018449662223542e-09, -6.03701597152433e-08, -5.006206575147258e-08, 4.225158307411925e-09, -1.7263777563489453e-09, -1.301844966222351e-09, 2.083858317129933e-09, 1.339493698423974e-08, -1.4340804302747794e-07, -1.6653974567565728e-07, -1.9059658876267624e-08, -6.037015971524323e-08, 1.3394936984239744e-08, 6.34442830695734e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 6.993579e-15 <= 1.000000e-12"
  initial_cost: 717.7019346129177
  final_cost: 1332.9829104684961
  iterations: 44
  rounds: 11
  seconds: 0.072512926
  residuals: 2750
  sigma0: 0.9999935898025966
  parameters: 84
  linear_solver: SPARSE_SCHUR
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 536.074229057767, fy_px: 536.0171297037942, cx_px: 342.36997832545893, cy_px: 235.5375444748627, distortion: [-0.26509069047977735, -0.04672737637210546, 0.0018332273553506848, -0.0003146712274506153, 0.2522647891295267], sigma: {source: declared, fx_px: 0.9281873160166775, fy_px: 0.9721550612810919, cx_px: 0.9717329369999027, cy_px: 1.070815302993287, distortion: [0.01164226902788534, 0.0908563424535125, 0.00023534939951640917, 0.00029795437506505704, 0.19755827507375684]}}
    right: {width_px: 640, height_px: 480, fx_px: 542.3562040866083, fy_px: 541.61637778147, cx_px: 328.32398276888455, cy_px: 246.9468555986236, distortion: [-0.28053842222740616, 0.10431493994968559, -0.0005581732665802383, 0.0013040557078166754, -0.023715884976898412], sigma: {source: declared, fx_px: 1.089334581687298, fy_px: 1.055161651461145, cx_px: 1.169612680277278, cy_px: 1.1738264149867192, distortion: [0.007610233896826764, 0.035385038198086055, 0.00023838332230800884, 0.0005583159998442443, 0.05201926886536829]}}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.009878899399948099, max_radius: 0.6618517286612072}
  right: {cells_seen: 29, cells: 40, min_radius: 0.029281144569824686, max_radius: 0.8064025115108642}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.151803916170792}
  per_camera:
    left: {points: 688, rms_px: 0.1460451388365855}
    right: {points: 687, rms_px: 0.15736000785273188}
  per_target:
    chess: {points: 1375, rms_px: 0.151803916170792}
  per_snapshot:
    1: {points: 106, rms_px: 0.14369462045254966}
    2: {points: 96, rms_px: 0.16464588144454198}
    3: {points: 108, rms_px: 0.15358785776207817}
    4: {points: 108, rms_px: 0.15416362232864017}
    5: {points: 105, rms_px: 0.1483535363874964}
    6: {points: 107, rms_px: 0.15105956571510412}
    7: {points: 105, rms_px: 0.1425979845523052}
    8: {points: 107, rms_px: 0.20067475757673886}
    9: {points: 106, rms_px: 0.15030804488828547}
    11: {points: 108, rms_px: 0.12099492181704531}
    12: {points: 108, rms_px: 0.15762090331299572}
    13: {points: 103, rms_px: 0.15222988114191188}
    14: {points: 108, rms_px: 0.11933477542328719}
noise:
  mode: estimated
  variance_iterations: 9
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.14841387758994654, used: 0.14841387758994654, agrees_with_declared: false, sigma_of_estimate: 0.002891849116145741, redundancy: 1332.4276049688851, residuals: 1376, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.14621327646410293, used: 0.14621327646410293, agrees_with_declared: false, sigma_of_estimate: 0.002847733035006196, redundancy: 1333.5723950311155, residuals: 1374, estimable: true, oblique_px: 0.07598976692481209, frame_px: 0}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.820465596269937}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.723692875534532}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.115310437507788}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.5141967295062813}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.094609499998988}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.182619305047111}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.601037931935523}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.195359456697384}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.213584838951284}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.3814175557034396}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.147991358590754}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.404284622019547}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.023954637602256}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.203626773554849}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 1.927485102480769}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.3539602827079484}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.5777429108798557}
  - {snapshot: 6, camera: right, target: chess, point: 8, error_px: 0.749160679931395}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.06879305647082}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.0749618738734903}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.5401970802857274}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.7824873325523983}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.246138191547285}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.4106209940978367}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 0.9895710879270477}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.8136564484020637}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.7433214633960752}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.115819311237793}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.836926439259531}
uncertainty:
  variance_factor: 0.9999871796462837
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.003689557
  strong_correlations: []
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9950073919564774, rotation_share: 0.9981736241643739}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.148 px, 0.5x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.146 px, 0.5x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
    - {severity: "note", finding: "camera/right: its translation along (0.10, -0.02, -1.00) in world is 19 times less certain than across it (sigma 0.8 mm)", advice: "add views that constrain it"}
