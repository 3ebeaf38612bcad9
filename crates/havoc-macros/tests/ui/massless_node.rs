// A model! error: massless node.
havoc_macros::model! {
    model bad {
        param k: stiffness = 1.0e4 N/m;
        input base: x;
        mass m1 = 1 kg;
        node n;
        link s: base -- n { k = k }
        link t: n -- m1 { k = k }
    }
}

fn main() {}
