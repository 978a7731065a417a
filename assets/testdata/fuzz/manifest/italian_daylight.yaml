%YAML:1.0
---
name: "Italian game, daylight, hand every 3rd ply"
camera: "camera.yaml"
start_fen: rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1
square_size_m: 4.0000000000000001e-02
border_width_m: 3.5000000000000003e-02
quad_decimate: 1.
stable_frames: 2
frames:
   - "000.jpg"
   - "001.jpg"
   - "002.jpg"
   - "003.jpg"
   - "004.jpg"
   - "005.jpg"
   - "006.jpg"
   - "007.jpg"
   - "008.jpg"
   - "009.jpg"
   - "010.jpg"
   - "011.jpg"
   - "012.jpg"
   - "013.jpg"
   - "014.jpg"
   - "015.jpg"
   - "016.jpg"
   - "017.jpg"
   - "018.jpg"
   - "019.jpg"
   - "020.jpg"
   - "021.jpg"
   - "022.jpg"
   - "023.jpg"
   - "024.jpg"
   - "025.jpg"
   - "026.jpg"
   - "027.jpg"
   - "028.jpg"
   - "029.jpg"
   - "030.jpg"
   - "031.jpg"
   - "032.jpg"
   - "033.jpg"
   - "034.jpg"
   - "035.jpg"
   - "036.jpg"
   - "037.jpg"
   - "038.jpg"
   - "039.jpg"
   - "040.jpg"
   - "041.jpg"
   - "042.jpg"
   - "043.jpg"
   - "044.jpg"
   - "045.jpg"
promotions:
   []
expected_uci:
   - e2e4
   - e7e5
   - g1f3
   - b8c6
   - f1c4
   - f8c5
   - c2c3
   - g8f6
   - d2d4
   - e5d4
   - c3d4
   - c5b4
   - c1d2
   - b4d2
   - b1d2
   - d7d5
   - e4d5
   - f6d5
   - e1g1
