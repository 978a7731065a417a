%YAML:1.0
---
name: "London system with queenside castling: side light, blur, off-centre pieces"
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
   - "011.kpg"
   - "012.jpg"
   - "013.jpg"
   - "014.jpg"
   - "015.jpg"
   - "016.jpg"
   - "017.jpg"
   - "c3
   - c8f5
   - d1d2
   - e7e6
   - e1c1
   - f8d6
