//! The report rendered by a real browser: `.ci/run` renders the report of
//! `cases/seed-table1.toml` with headless Chromium to a PNG and points
//! `PRECRASH_BROWSER_PNG` at it. This test decodes that PNG (with the `png`
//! crate, checked here on a PNG made by Python and on PNGs it encodes) and
//! checks that the page rendered: not blank, text drawn, and the sketch's two
//! vehicle fills and the status box present in their exact colours. Without
//! the variable it says it skipped.

/// An 8-bit RGB image.
struct Image {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

/// Decodes an 8-bit RGB or RGBA PNG (alpha dropped; the crate undoes the
/// filters and any interlacing).
fn decode_png(png: &[u8]) -> Result<Image, String> {
    let mut reader = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .map_err(|e| format!("PNG: {e}"))?;
    let size = reader
        .output_buffer_size()
        .ok_or("PNG: the image is too large")?;
    let mut buf = vec![0u8; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("PNG: {e}"))?;
    let channels = match (info.color_type, info.bit_depth) {
        (png::ColorType::Rgb, png::BitDepth::Eight) => 3,
        (png::ColorType::Rgba, png::BitDepth::Eight) => 4,
        (c, d) => return Err(format!("PNG: {c:?} at {d:?} not read here")),
    };
    let (width, height) = (info.width as usize, info.height as usize);
    let rgb = buf[..info.buffer_size()]
        .chunks_exact(info.line_size)
        .flat_map(|line| line[..width * channels].chunks_exact(channels))
        .map(|p| [p[0], p[1], p[2]])
        .collect::<Vec<_>>();
    if rgb.len() != width * height {
        return Err(format!("PNG: {} pixels for {width}×{height}", rgb.len()));
    }
    Ok(Image { width, height, rgb })
}

/// A `width`×`height` PNG of `pixels` (RGB or RGBA by `channels`), encoded
/// by the `png` crate with `filter`.
fn encode_png(
    width: u32,
    height: u32,
    channels: usize,
    pixels: &[u8],
    filter: png::Filter,
) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = png::Encoder::new(&mut out, width, height);
    e.set_color(if channels == 3 {
        png::ColorType::Rgb
    } else {
        png::ColorType::Rgba
    });
    e.set_depth(png::BitDepth::Eight);
    e.set_filter(filter);
    let mut w = e.write_header().unwrap();
    w.write_image_data(pixels).unwrap();
    w.finish().unwrap();
    out
}

fn hex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

#[test]
fn the_decoder_reads_what_the_png_crate_encodes() {
    // A 37×23 gradient (odd sizes: no row is a whole number of words).
    let (w, h) = (37usize, 23usize);
    let pixel = |x: usize, y: usize| {
        [
            ((x * 7 + y * 3) % 256) as u8,
            ((x * y + 11) % 256) as u8,
            ((255 - x * 5) % 256) as u8,
        ]
    };
    for channels in [3, 4] {
        for filter in [
            png::Filter::NoFilter,
            png::Filter::Sub,
            png::Filter::Up,
            png::Filter::Avg,
            png::Filter::Paeth,
            png::Filter::Adaptive,
        ] {
            let mut data = Vec::new();
            for y in 0..h {
                for x in 0..w {
                    data.extend(pixel(x, y));
                    if channels == 4 {
                        data.push((x * 9 % 256) as u8);
                    }
                }
            }
            let png = encode_png(w as u32, h as u32, channels, &data, filter);
            let what = format!("{channels} channels, {filter:?}");
            let img = decode_png(&png).expect(&what);
            assert_eq!((img.width, img.height), (w, h), "{what}");
            for y in 0..h {
                for x in 0..w {
                    assert_eq!(img.rgb[y * w + x], pixel(x, y), "{what}: ({x}, {y})");
                }
            }
            // A damaged image is an error, not a panic.
            let mut bad = png.clone();
            let n = bad.len();
            bad[n - 20] ^= 0x5a;
            assert!(decode_png(&bad).is_err(), "{what}");
            assert!(decode_png(&png[..png.len() / 2]).is_err(), "{what}");
        }
    }
    assert!(decode_png(b"GIF89a").is_err());
}

#[test]
fn png_reader_undoes_all_five_filters() {
    // A 4×5 RGB image whose rows use filters 0 to 4, made with Python.
    let png = hex(concat!(
        "89504e470d0a1a0a0000000d4948445200000004000000050802000000edcfda8c000000404944415478da",
        "63606060b06167a8e063d822cac0c86b04e48840101390c36b24c26ba4c16b64c32c95c2a02aaba12a6ba4",
        "2a6bc302926117e165d7e065b70100eb920722af243ef90000000049454e44ae426082"
    ));
    let img = decode_png(&png).unwrap();
    assert_eq!((img.width, img.height), (4, 5));
    for y in 0..5usize {
        for x in 0..4usize {
            let expected = [
                ((x * 60 + y * 13) % 256) as u8,
                ((y * 50 + x * 7) % 256) as u8,
                ((x * y * 20) % 256) as u8,
            ];
            assert_eq!(img.rgb[y * 4 + x], expected, "pixel ({x}, {y})");
        }
    }
}

#[test]
fn browser_rendered_the_seed_report() {
    let Some(path) = std::env::var_os("PRECRASH_BROWSER_PNG") else {
        println!(
            "skipped: PRECRASH_BROWSER_PNG is not set (.ci/run sets it to Chromium's screenshot of the seed report)"
        );
        return;
    };
    let png = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: cannot read the screenshot: {e}",
            path.to_string_lossy()
        )
    });
    let img = decode_png(&png).expect("the screenshot decodes");
    // --window-size=1280,3000.
    assert_eq!((img.width, img.height), (1280, 3000));
    let count = |f: &dyn Fn(&[u8; 3]) -> bool| img.rgb.iter().filter(|p| f(p)).count();
    let total = img.rgb.len();
    let non_white = count(&|p| *p != [255, 255, 255]);
    let dark = count(&|p| p.iter().all(|c| *c < 96));
    let exact = |c: [u8; 3]| count(&|p| *p == c);
    println!(
        "screenshot {}×{}: {:.1} % not white, {dark} dark (text) pixels",
        img.width,
        img.height,
        100.0 * non_white as f64 / total as f64
    );
    assert!(
        non_white * 20 > total,
        "blank page: {non_white} of {total} pixels not white"
    );
    assert!(dark > 20_000, "too little text: {dark} dark pixels");
    // The sketch's vehicle fills (#DBE7F5, #FBE6D0): each nominal outline is
    // a 4.5 m × 1.8 m rectangle, thousands of pixels at the sketch's scale.
    let (fill1, fill2) = (exact([0xdb, 0xe7, 0xf5]), exact([0xfb, 0xe6, 0xd0]));
    assert!(
        fill1 > 10_000 && fill2 > 10_000,
        "vehicle fills: {fill1}, {fill2}"
    );
    // The status box's border (#2E7D32, converged).
    let status = exact([0x2e, 0x7d, 0x32]);
    assert!(status > 1_000, "status box: {status} pixels");
}
